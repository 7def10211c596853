"""One step of the Strömbom world, in numba: the sheep update, the shepherd's actuation, the feature frame.

State of an episode: sheep positions A (N, 2), sheep headings H (N, 2) (the unit direction of each sheep's
last step, zero if it did not move), and the shepherd position S (2,). The kernels draw no random numbers:
the noise of a step comes in as arrays drawn from a seeded numpy Generator (sim.starts), so a seed fixes an
episode exactly and every kernel can be checked against a plain-numpy reference with the same draws.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim.settings import PACKED_FIELDS
from sim.vocabulary import (
    S_COLLECT, S_DELTA_S, S_DRIVE, S_FN, S_FORCE, S_FURTHEST, S_FURTHEST_DIST, S_GCM, S_GOAL,
    S_GOAL_RADIUS, S_HEADING, S_L, S_N, S_NEAREST, S_NN, S_RA, S_RS, S_SHEPHERD, S_SPEED, S_SPREAD,
    S_T, S_TMAX,
)

# Indices into the packed world-parameter vector (sim.settings.PACKED_FIELDS).
(W_N, W_NN, W_L, W_RS, W_RA, W_RHO_A, W_C, W_RHO_S, W_H, W_E, W_DELTA, W_P, W_DELTA_S,
 W_GOAL_X, W_GOAL_Y, W_GOAL_RADIUS, W_STOP_FACTOR, W_SLOWDOWN) = range(len(PACKED_FIELDS))

# Per-sheep noise of one step: a random direction (angle) and a uniform draw for the grazing decision.
NOISE_ANGLE, NOISE_GRAZE = 0, 1
TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _unit_into(x, y, out, k):
    """out[k], out[k+1] = unit(x, y); the zero vector stays zero."""
    d = math.sqrt(x * x + y * y)
    if d > 0.0:
        out[k] = x / d
        out[k + 1] = y / d
    else:
        out[k] = 0.0
        out[k + 1] = 0.0


@njit(cache=True)
def _select(buf, lo, hi, k):
    """The k-th smallest (0-based, lo <= k < hi) of buf[lo:hi], by in-place quickselect (median-of-three)."""
    hi -= 1
    while hi > lo:
        mid = (lo + hi) // 2
        a, b, c = buf[lo], buf[mid], buf[hi]
        pivot = max(min(a, b), min(max(a, b), c))
        i, j = lo, hi
        while i <= j:
            while buf[i] < pivot:
                i += 1
            while buf[j] > pivot:
                j -= 1
            if i <= j:
                buf[i], buf[j] = buf[j], buf[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return buf[k]
    return buf[k]


# How far from the guessed rank the exact rank may fall before a full quickselect is cheaper.
_NEAR_RANKS = 8


@njit(cache=True)
def _kth_smallest(buf, m, k, guess):
    """The k-th smallest (0-based) of buf[:m], exactly; `guess` is a value expected to rank near k.

    Neighbourhoods change little from one step to the next, so last step's threshold splits this step's
    distances within a few ranks of k: one branch-free partition around it, then a few passes of max (or
    min) extraction, instead of a quickselect whose unpredictable branches dominate the step. A guess that
    is off (or <= 0, unknown) only costs time: the answer is exact whatever the guess.
    """
    if guess <= 0.0:
        return _select(buf, 0, m, k)
    c = 0
    for q in range(m):  # branch-free Lomuto partition: buf[:c] < guess <= buf[c:]
        x = buf[q]
        buf[q] = buf[c]
        buf[c] = x
        c += x < guess
    if c > k:
        d = c - 1 - k  # k-th smallest = d-th largest of buf[:c]
        if d >= _NEAR_RANKS:
            return _select(buf, 0, c, k)
        for r in range(d + 1):
            top = c - 1 - r
            best, value = 0, buf[0]
            for q in range(1, top + 1):
                x = buf[q]
                better = x > value
                best = q if better else best
                value = x if better else value
            buf[best], buf[top] = buf[top], value
        return buf[k]
    d = k - c  # k-th smallest = d-th smallest of buf[c:m]
    if d >= _NEAR_RANKS:
        return _select(buf, c, m, k)
    for r in range(d + 1):
        low = c + r
        best, value = low, buf[low]
        for q in range(low + 1, m):
            x = buf[q]
            better = x < value
            best = q if better else best
            value = x if better else value
        buf[best], buf[low] = buf[low], value
    return buf[k]


@njit(cache=True)
def _local_centre_of_mass(A, D2, i, n, buf, guess, out):
    """out[0:2] = the centre of mass of the n sheep nearest to sheep i (itself excluded).

    Ties in distance go to the lower index, as a stable argsort would choose. guess[i] holds the squared
    distance of sheep i's n-th neighbour from the last call (0 if unknown) and is updated.
    """
    N = A.shape[0]
    sx, sy = 0.0, 0.0
    if n == N - 1:  # every other sheep: no selection needed
        for j in range(N):
            if j != i:
                sx += A[j, 0]
                sy += A[j, 1]
        out[0] = sx / n
        out[1] = sy / n
        return
    m = 0
    for j in range(N):
        if j != i:
            buf[m] = D2[i, j]
            m += 1
    threshold = _kth_smallest(buf, m, n - 1, guess[i])
    guess[i] = threshold
    count = 0
    for j in range(N):  # branch-free: with n near N/2 this test is a coin toss the predictor cannot learn
        inside = (D2[i, j] < threshold) & (j != i)
        sx += inside * A[j, 0]
        sy += inside * A[j, 1]
        count += inside
    for j in range(N):
        if count == n:
            break
        if j != i and D2[i, j] == threshold:
            sx += A[j, 0]
            sy += A[j, 1]
            count += 1
    out[0] = sx / n
    out[1] = sy / n


@njit(cache=True)
def sheep_step(A, H, S, w, noise, A_out, H_out, D2, buf, guess):
    """Move every sheep one step (Strömbom 2014): A, H -> A_out, H_out.

    A, H, A_out, H_out: (N, 2); S: (2,) shepherd position; w: packed world parameters; noise: (N, 2) of
    [direction angle, grazing uniform]; D2: (N, N) and buf: (N,) scratch; guess: (N,) each sheep's last
    n-th-neighbour distance, kept between steps to speed up the LCM (zeros at the start; any values give
    the same result).
    A sheep within r_s of the shepherd takes H' = h H + c C + rho_a Ra + rho_s Rs + e eps and steps delta
    along unit(H'). A sheep farther away grazes: it is still repelled by sheep closer than r_a, and with
    probability p it also takes a random step; H' = rho_a Ra (+ eps when it grazes), a step of delta along
    unit(H') if H' is not zero.
    """
    N = A.shape[0]
    n = int(w[W_NN])
    r_a2 = w[W_RA] * w[W_RA]
    r_s = w[W_RS]
    for i in range(N):
        D2[i, i] = 0.0
        for j in range(i + 1, N):
            dx = A[i, 0] - A[j, 0]
            dy = A[i, 1] - A[j, 1]
            d2 = dx * dx + dy * dy
            D2[i, j] = d2
            D2[j, i] = d2
    tmp = np.empty(2)
    for i in range(N):
        # Ra: normalised sum of unit vectors away from sheep closer than r_a
        rx, ry = 0.0, 0.0
        for j in range(N):
            if j != i and D2[i, j] < r_a2:
                d = math.sqrt(D2[i, j])
                if d > 0.0:
                    rx += (A[i, 0] - A[j, 0]) / d
                    ry += (A[i, 1] - A[j, 1]) / d
        _unit_into(rx, ry, tmp, 0)
        rax, ray = tmp[0], tmp[1]
        ex = math.cos(noise[i, NOISE_ANGLE])
        ey = math.sin(noise[i, NOISE_ANGLE])
        sdx = A[i, 0] - S[0]
        sdy = A[i, 1] - S[1]
        if math.sqrt(sdx * sdx + sdy * sdy) <= r_s:
            cx, cy = 0.0, 0.0
            if n > 0:
                _local_centre_of_mass(A, D2, i, n, buf, guess, tmp)
                _unit_into(tmp[0] - A[i, 0], tmp[1] - A[i, 1], tmp, 0)
                cx, cy = tmp[0], tmp[1]
            _unit_into(sdx, sdy, tmp, 0)
            hx = w[W_H] * H[i, 0] + w[W_C] * cx + w[W_RHO_A] * rax + w[W_RHO_S] * tmp[0] + w[W_E] * ex
            hy = w[W_H] * H[i, 1] + w[W_C] * cy + w[W_RHO_A] * ray + w[W_RHO_S] * tmp[1] + w[W_E] * ey
        else:
            hx = w[W_RHO_A] * rax
            hy = w[W_RHO_A] * ray
            if noise[i, NOISE_GRAZE] < w[W_P]:
                hx += ex
                hy += ey
        _unit_into(hx, hy, tmp, 0)
        H_out[i, 0] = tmp[0]
        H_out[i, 1] = tmp[1]
        A_out[i, 0] = A[i, 0] + w[W_DELTA] * tmp[0]
        A_out[i, 1] = A[i, 1] + w[W_DELTA] * tmp[1]


@njit(cache=True)
def shepherd_step(S, heading, speed, noise_angle, w, S_out):
    """Move the shepherd: a step of speed * delta_s along unit((cos, sin)(heading) + e (cos, sin)(noise))."""
    s = min(max(speed, 0.0), 1.0)
    if s > 0.0:
        dx = math.cos(heading) + w[W_E] * math.cos(noise_angle)
        dy = math.sin(heading) + w[W_E] * math.sin(noise_angle)
        d = math.sqrt(dx * dx + dy * dy)
        if d > 0.0:
            S_out[0] = S[0] + s * w[W_DELTA_S] * dx / d
            S_out[1] = S[1] + s * w[W_DELTA_S] * dy / d
            return
    S_out[0] = S[0]
    S_out[1] = S[1]


@njit(cache=True)
def write_frame(A, S, heading, speed, t, T, w, frame):
    """Fill a feature frame (sim.vocabulary) from the state after step t."""
    N = A.shape[0]
    gx, gy = 0.0, 0.0
    for i in range(N):
        gx += A[i, 0]
        gy += A[i, 1]
    gx /= N
    gy /= N
    far_i, far_d, spread, nearest = 0, -1.0, 0.0, np.inf
    for i in range(N):
        d = math.sqrt((A[i, 0] - gx) ** 2 + (A[i, 1] - gy) ** 2)
        spread += d
        if d > far_d:
            far_i, far_d = i, d
        ds = math.sqrt((A[i, 0] - S[0]) ** 2 + (A[i, 1] - S[1]) ** 2)
        if ds < nearest:
            nearest = ds
    r_a = w[W_RA]
    frame[S_SHEPHERD] = S[0]
    frame[S_SHEPHERD + 1] = S[1]
    frame[S_HEADING] = heading % TWO_PI
    frame[S_SPEED] = speed
    frame[S_GCM] = gx
    frame[S_GCM + 1] = gy
    fx, fy = A[far_i, 0], A[far_i, 1]
    frame[S_FURTHEST] = fx
    frame[S_FURTHEST + 1] = fy
    frame[S_FURTHEST_DIST] = far_d
    # collecting point: r_a behind the furthest sheep, on the line from the GCM through it
    _unit_into(fx - gx, fy - gy, frame, S_COLLECT)
    frame[S_COLLECT] = fx + r_a * frame[S_COLLECT]
    frame[S_COLLECT + 1] = fy + r_a * frame[S_COLLECT + 1]
    # driving point: r_a sqrt(N) behind the GCM, on the side away from the goal
    _unit_into(gx - w[W_GOAL_X], gy - w[W_GOAL_Y], frame, S_DRIVE)
    back = r_a * math.sqrt(N)
    frame[S_DRIVE] = gx + back * frame[S_DRIVE]
    frame[S_DRIVE + 1] = gy + back * frame[S_DRIVE + 1]
    frame[S_GOAL] = w[W_GOAL_X]
    frame[S_GOAL + 1] = w[W_GOAL_Y]
    frame[S_FN] = r_a * N ** (2.0 / 3.0)
    frame[S_FORCE] = 1.0 if nearest <= w[W_RS] else 0.0
    frame[S_NEAREST] = nearest
    frame[S_SPREAD] = spread / N
    frame[S_T] = t
    frame[S_TMAX] = T
    frame[S_N] = N
    frame[S_NN] = w[W_NN]
    frame[S_L] = w[W_L]
    frame[S_RA] = r_a
    frame[S_RS] = w[W_RS]
    frame[S_DELTA_S] = w[W_DELTA_S]
    frame[S_GOAL_RADIUS] = w[W_GOAL_RADIUS]
