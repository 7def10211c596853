"""A slow, plain-numpy reference of one world step and one feature frame: the kernels are tested against it.

Written for reading, not speed: the same rules as sim.world, one sheep at a time, with nothing shared but
the packed parameter order and the frame layout.
"""

from __future__ import annotations

import numpy as np

from sim.settings import P
from sim.vocabulary import BY_NAME, FRAME_SIZE


def _unit(v: np.ndarray) -> np.ndarray:
    d = float(np.hypot(v[0], v[1]))
    return v / d if d > 0 else np.zeros(2)


def sheep_step(A: np.ndarray, H: np.ndarray, S: np.ndarray, w: np.ndarray, noise: np.ndarray):
    """(A', H') after one step of every sheep (Strömbom 2014), from the same noise as sim.world.sheep_step."""
    N = A.shape[0]
    n = int(w[P["n"]])
    A_new, H_new = np.empty_like(A), np.empty_like(H)
    for i in range(N):
        others = [j for j in range(N) if j != i]
        dist = np.array([np.hypot(*(A[i] - A[j])) for j in others])
        close = [j for j, d in zip(others, dist) if d < w[P["r_a"]]]
        repulsion = _unit(sum((_unit(A[i] - A[j]) for j in close), np.zeros(2)))
        eps = np.array([np.cos(noise[i, 0]), np.sin(noise[i, 0])])
        if np.hypot(*(A[i] - S)) <= w[P["r_s"]]:
            attraction = np.zeros(2)
            if n > 0:
                squared = np.array([np.sum((A[i] - A[j]) ** 2) for j in others])
                nearest = [others[k] for k in np.argsort(squared, kind="stable")[:n]]
                attraction = _unit(A[nearest].mean(axis=0) - A[i])
            away = _unit(A[i] - S)
            heading = (w[P["h"]] * H[i] + w[P["c"]] * attraction + w[P["rho_a"]] * repulsion
                       + w[P["rho_s"]] * away + w[P["e"]] * eps)
        else:
            heading = w[P["rho_a"]] * repulsion + (eps if noise[i, 1] < w[P["p"]] else 0.0)
        H_new[i] = _unit(heading)
        A_new[i] = A[i] + w[P["delta"]] * H_new[i]
    return A_new, H_new


def shepherd_step(S: np.ndarray, heading: float, speed: float, noise_angle: float, w: np.ndarray) -> np.ndarray:
    """The shepherd's next position for a commanded heading and speed."""
    speed = min(max(speed, 0.0), 1.0)
    if speed == 0.0:
        return S.copy()
    direction = _unit(np.array([np.cos(heading), np.sin(heading)])
                      + w[P["e"]] * np.array([np.cos(noise_angle), np.sin(noise_angle)]))
    return S + speed * w[P["delta_s"]] * direction


def frame(A: np.ndarray, S: np.ndarray, heading: float, speed: float, t: int, T: int, w: np.ndarray) -> np.ndarray:
    """The feature frame of a state, built by name from the vocabulary."""
    N = A.shape[0]
    # summed in index order, with distances as sqrt(dx^2 + dy^2), like the kernel: an exact tie for the
    # furthest sheep (two sheep are always equidistant from their GCM) must break the same way
    gcm = np.zeros(2)
    for a in A:
        gcm += a
    gcm /= N
    to_gcm = np.sqrt(((A - gcm) ** 2).sum(axis=1))
    k = int(np.argmax(to_gcm))
    furthest = A[k]
    goal = np.array([w[P["goal_x"]], w[P["goal_y"]]])
    nearest = float(np.min(np.hypot(*(A - S).T)))
    values = {
        "shepherd": S,
        "shepherd_heading": heading % (2 * np.pi),
        "shepherd_speed": speed,
        "gcm": gcm,
        "furthest": furthest,
        "furthest_dist": to_gcm[k],
        "collect_point": furthest + w[P["r_a"]] * _unit(furthest - gcm),
        "drive_point": gcm + w[P["r_a"]] * np.sqrt(N) * _unit(gcm - goal),
        "goal": goal,
        "f_N": w[P["r_a"]] * N ** (2 / 3),
        "force": float(nearest <= w[P["r_s"]]),
        "nearest_sheep_dist": nearest,
        "spread": float(to_gcm.mean()),
        "t": t,
        "T": T,
        "N": N,
        "n": w[P["n"]],
        "L": w[P["L"]],
        "r_a": w[P["r_a"]],
        "r_s": w[P["r_s"]],
        "delta_s": w[P["delta_s"]],
        "goal_radius": w[P["goal_radius"]],
    }
    out = np.zeros(FRAME_SIZE)
    for name, value in values.items():
        out[list(BY_NAME[name].slots)] = value
    return out
