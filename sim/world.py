"""One step of the Strömbom world, in numba: the sheep update, the shepherd's actuation, the feature frame.

State of an episode: sheep positions A (N, 2), sheep headings H (N, 2) (the unit direction of each sheep's
last step, zero if it did not move), and the shepherd position S (2,). The kernels draw no random numbers:
the noise of a step comes in as arrays drawn from a seeded numpy Generator (sim.starts), so a seed fixes an
episode exactly and every kernel can be checked against a plain-numpy reference with the same draws.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from sim.bits import CHUNK, MASK_BITS, distance_chunk, inside_chunk, popcount, trailing_zeros
from sim.extremes import LANES as EXTREME_LANES, near_extremes
from sim.lanes import simd_doubles
from sim.settings import PACKED_FIELDS
from sim.vocabulary import (
    S_MEMORY, S_COLLECT, S_DELTA_S, S_DRIVE, S_FN, S_FORCE, S_FURTHEST, S_FURTHEST_DIST, S_GCM, S_GOAL,
    S_GOAL_RADIUS, S_HEADING, S_L, S_N, S_NEAREST, S_NN, S_RA, S_RS, S_SHEPHERD, S_SPEED, S_SPREAD,
    S_T, S_TMAX,
)

# Indices into the packed world-parameter vector (sim.settings.PACKED_FIELDS).
(W_N, W_NN, W_L, W_RS, W_RA, W_RHO_A, W_C, W_RHO_S, W_H, W_E, W_DELTA, W_P, W_DELTA_S,
 W_GOAL_X, W_GOAL_Y, W_GOAL_RADIUS, W_STOP_FACTOR, W_SLOWDOWN, W_FN) = range(len(PACKED_FIELDS))

# A sheep's noise of one step as the step uses it (sim.starts.noise_terms): the unit vector eps_i of its drawn
# direction, and the uniform of its grazing decision.
NOISE_COS, NOISE_SIN, NOISE_GRAZE = 0, 1, 2
TWO_PI = 2.0 * math.pi

# The work arrays of sheep_step for one episode (sheep_scratch): squared distances D2 (N, W) and bits, the same
# memory read as int64 (_threshold_bits), buf (N,) for a quickselect, near (N, W) int64, the one that carries
# over between steps: near[i, j] = 1 if sheep j was one of sheep i's n nearest neighbours at the last step, a
# hint that only speeds the LCM up (zero at an episode's start; any values give the same result), and terms
# (TERMS, W), one row per quantity of a step, one column per sheep (rows T_* below): the sheep's coordinates
# apart, its sums (repulsion, its n nearest neighbours' positions), whether the shepherd is within its reach,
# its heading and noise, and its new heading; the last two rows are a buffer of one sheep's neighbours'
# coordinates (_inside_gathered, for a flock wider than a mask). Contiguous rows, so that the loops over sheep
# vectorise.
SheepScratch = namedtuple("SheepScratch", ["D2", "bits", "buf", "near", "terms"])
(T_X, T_Y, T_RX, T_RY, T_SX, T_SY, T_REACH, T_HX, T_HY, T_EX, T_EY, T_GRAZE, T_UX, T_UY, T_BX, T_BY) = range(16)
TERMS = 16
# terms has a column per sheep, and more up to W, a multiple of LANES (the doubles of one SIMD register), so
# that _headings runs in whole vectors: with N = 20 a scalar tail of four sheep cost as much as the sixteen
# others. So do D2's rows (their extra columns hold +inf, which no threshold of a clean row reaches, and the
# float paths read N columns). Any widths N <= W(D2) <= W(terms) give the same results; the extra columns of
# terms hold nothing anyone reads.
LANES = simd_doubles()


@njit(cache=True)
def terms_width(N):
    """The columns of SheepScratch.terms for N sheep: N rounded up to a multiple of LANES."""
    return (N + LANES - 1) // LANES * LANES


@njit(cache=True)
def sheep_scratch(N):
    """Work arrays of sheep_step for N sheep, as at the start of an episode."""
    W = terms_width(N)
    D2 = np.zeros((N, W))
    return SheepScratch(D2, D2.view(np.int64), np.zeros(N), np.zeros((N, W), dtype=np.int64), np.zeros((TERMS, W)))


@njit(cache=True, inline="always")
def _unit(x, y):
    """unit(x, y) as a pair; the zero vector stays zero."""
    d = math.sqrt(x * x + y * y)
    if d > 0.0:
        return x / d, y / d
    return 0.0, 0.0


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


@njit(cache=True, inline="always")
def _count_equal(D2, i, value, N):
    c = 0
    for j in range(N):
        c += D2[i, j] == value
    return c


@njit(cache=True, inline="always")
def _largest_below(D2, i, bound, N):
    """The largest of the first N entries of row i below `bound` (-1 if none: distances are >= 0)."""
    m = -1.0
    for j in range(N):
        x = D2[i, j]
        m = x if (x < bound) & (x > m) else m
    return m


@njit(cache=True, inline="always")
def _smallest_from(D2, i, bound, strict, N):
    """The smallest of the first N entries of row i at or above `bound` (strictly above with `strict`); +inf
    if none."""
    m = np.inf
    for j in range(N):
        x = D2[i, j]
        above = (x > bound) if strict else (x >= bound)
        m = x if above & (x < m) else m
    return m


@njit(cache=True, inline="always")
def _neighbour_threshold(D2, i, k, guess, buf):
    """The k-th smallest (0-based, ties counted) of D2[i, j] over j != i; D2[i, i] must hold +inf.

    Neighbourhoods change little from one step to the next, so last step's threshold (`guess`) ranks within
    a few places of k: count the entries below it, then walk from it to the k-th value by read-only passes
    over the row, each finding the next distinct value and how often it occurs. No writes and no data-
    dependent swaps, unlike a quickselect, whose mispredicted branches dominated the step. Exact whatever
    the guess; a bad guess (or none, 0) only costs passes. A row that holds no k-th value (a NaN position)
    gets a quickselect over a copy (in buf, (N,) scratch) after N passes, so the walk always ends. Only the
    first N columns of D2 are read (it may have more: SheepScratch).
    """
    N = buf.shape[0]
    # one pass: how many are below the guess, the largest of them and the smallest of the rest; when the
    # guess ranks within a place of k these answer, ties or not (all below the guess rank before the rest)
    below, top, bottom = 0, -1.0, np.inf
    for j in range(N):
        x = D2[i, j]
        under = x < guess
        below += under
        top = x if under & (x > top) else top
        bottom = x if (not under) & (x < bottom) else bottom
    if below == k + 1:
        return top
    if below == k:
        return bottom
    if below > k:  # walk down through the values below the guess
        d, bound = below - 1 - k, guess
        for _ in range(N):
            value = _largest_below(D2, i, bound, N)
            ties = _count_equal(D2, i, value, N)
            if ties > d:
                return value
            d, bound = d - ties, value
    else:  # walk up from the guess
        d, bound, strict = k - below, guess, False
        for _ in range(N):
            value = _smallest_from(D2, i, bound, strict, N)
            ties = _count_equal(D2, i, value, N)
            if ties > d:
                return value
            d, bound, strict = d - ties, value, True
    m = 0
    for j in range(N):
        if j != i:
            buf[m] = D2[i, j]
            m += 1
    return _select(buf, 0, m, k)


# The bits of +inf as an int64. Squared distances are >= +0.0 (never -0.0), and non-negative doubles other
# than NaN order as their bits do, read as int64: on a row without NaN the threshold's passes can compare bits,
# and integer minima, maxima and counts vectorise where floating-point ones (NaN-aware) do not.
INF_BITS = 0x7FF0000000000000
NOT_FOUND = -2


@njit(cache=True, inline="always")
def _threshold_bits(U, i, k, guess):
    """_neighbour_threshold on the bits U (int64) of a row of D2 that holds no NaN, guess as bits too: the same
    passes, the same answer (as bits), or NOT_FOUND where _neighbour_threshold would fall back to a quickselect."""
    N = U.shape[1]
    below, top, bottom = 0, -1, INF_BITS
    for j in range(N):
        u = U[i, j]
        under = u < guess
        below += under
        top = max(top, u if under else -1)
        bottom = min(bottom, INF_BITS if under else u)
    if below == k + 1:
        return top
    if below == k:
        return bottom
    # the walks' first values are the first pass's top and bottom: each step then counts a value's ties and
    # finds the next value, one pass each
    if below > k:  # walk down through the values below the guess
        d, value = below - 1 - k, top
        for _ in range(N):
            ties = 0
            for j in range(N):
                ties += U[i, j] == value
            if ties > d:
                return value
            d, bound, value = d - ties, value, -1
            for j in range(N):
                u = U[i, j]
                value = max(value, u if u < bound else -1)
    else:  # walk up from the guess
        d, value = k - below, bottom
        for _ in range(N):
            ties = 0
            for j in range(N):
                ties += U[i, j] == value
            if ties > d:
                return value
            d, bound, value = d - ties, value, INF_BITS
            for j in range(N):
                u = U[i, j]
                value = min(value, u if u > bound else INF_BITS)
    return NOT_FOUND


@njit(cache=True, inline="always")
def _sums_within(A, M, i, n, threshold, near, bx, by):
    """The sums of _neighbour_sums from a clean row's threshold: the same sums in the same order, the sheep inside
    the threshold in index order and then the tied. M: the distances D2, or their bits U (the threshold as bits
    too: the same compares). The lowest tied index is noted on the way: the tie-break loop is only needed when
    more than one tied sheep is taken."""
    if A.shape[0] <= MASK_BITS:
        m, sx, sy, tie = _inside_by_mask(A, M, i, threshold, near)
    else:
        m, sx, sy, tie = _inside_gathered(A, M, i, threshold, near, bx, by)
    if m == n - 1 and tie >= 0:  # one tied sheep to take: the n-th neighbour
        near[i, tie] = 1
        return sx + A[tie, 0], sy + A[tie, 1]
    return _add_tied(A, M, i, n, threshold, m, sx, sy, near)


@njit(cache=True, inline="always")
def _inside_by_mask(A, M, i, threshold, near):
    """(how many, sum of x, sum of y, lowest tied index or -1) of the sheep strictly inside the threshold, which
    are marked near sheep i: their mask is made in one branch-free pass, then its bits are walked, so the
    chain of additions is as long as the sheep added and no branch depends on who is inside (sim.bits).

    M: the distances D2 or their bits, of a clean row, so the threshold is finite and the row's +inf (to sheep i
    itself and in the columns past the flock) is neither inside nor tied: the pass runs over the whole row and
    needs no test of j != i. The pass is a vector compare per CHUNK columns (sim.bits.inside_chunk): as a loop,
    LLVM ran it 8 columns an iteration and a 20-sheep row ended with a scalar tail of 4 (the pass and the walk
    of a 20-sheep row, timed in a loop: 16.2 ns, against 24.6 ns for the loop, on a Zen 3)."""
    m, inside_mask, tied_mask = 0, np.int64(0), np.int64(0)
    W = M.shape[1]
    if W % CHUNK == 0 and W <= MASK_BITS:  # whole chunks: a vector compare each (sim.bits)
        row, marks = M[i], near[i]
        for c in range(0, W, CHUNK):
            inside, tied = inside_chunk(row, marks, c, threshold)
            inside_mask |= inside << c
            tied_mask |= tied << c
        m = popcount(inside_mask)
    else:
        for j in range(W):
            u = M[i, j]
            inside = u < threshold
            near[i, j] = inside
            m += inside
            inside_mask |= np.int64(inside) << (j & (MASK_BITS - 1))
            tied_mask |= np.int64(u == threshold) << (j & (MASK_BITS - 1))
    sx, sy = 0.0, 0.0
    while inside_mask != 0:
        j = trailing_zeros(inside_mask)
        inside_mask &= inside_mask - 1
        sx += A[j, 0]
        sy += A[j, 1]
    return m, sx, sy, (trailing_zeros(tied_mask) if tied_mask != 0 else -1)


@njit(cache=True, inline="always")
def _inside_gathered(A, U, i, threshold, near, bx, by):
    """_inside_by_mask for a flock wider than a mask: the sheep inside are gathered first (bx, by: (N,)
    buffers) without a branch, then summed."""
    m, tie = 0, -1
    for j in range(A.shape[0]):
        u = U[i, j]
        other = j != i
        inside = (u < threshold) & other
        bx[m] = A[j, 0]
        by[m] = A[j, 1]
        near[i, j] = inside
        m += inside
        tie = j if (tie < 0) & (u == threshold) & other else tie
    sx, sy = 0.0, 0.0
    for q in range(m):
        sx += bx[q]
        sy += by[q]
    return m, sx, sy, tie


@njit(cache=True, inline="always")
def _add_tied(A, M, i, n, threshold, count, sx, sy, near):
    """Add to the sums (sx, sy of `count` sheep) the sheep at the threshold, lowest index first, until there
    are n, and mark them near sheep i. M: the distances, or their bits (the same threshold)."""
    for j in range(A.shape[0]):
        if count == n:
            break
        if j != i and M[i, j] == threshold:
            sx += A[j, 0]
            sy += A[j, 1]
            count += 1
            near[i, j] = 1
    return sx, sy


@njit(cache=True, inline="always")
def _swapped_threshold(p1, p2, p3, o1, o2, o3):
    """The n-th smallest distance of a row from near_extremes' figures of a partition into n marked and the
    others, when at most two swapped (p3 <= o3). With the marked sorted down (p1 >= p2 >= ...) and the others up
    (o1 <= o2 <= ...), the n smallest are the marked but for their s largest, and the s smallest others, where s
    counts the places t with p_t > o_t (they come first: p_t falls and o_t rises with t). The n-th smallest of
    them is then max(p_(s+1), o_s), ties counted (o_0 below everything). Selects, not branches: s is 0, 1 or 2
    from one sheep to the next as the predictor cannot learn."""
    t = p1
    t = max(p2, o1) if p1 > o1 else t
    t = max(p3, o2) if p2 > o2 else t
    return t


@njit(cache=True, inline="always")
def _near_bounds(U, near, i):
    """(how many sheep were near sheep i at the last step, the largest of row i's bits over them (0, the bits
    of +0.0, if none), the smallest over the others), in one pass: on the rows near_extremes does not settle,
    the largest is _threshold_bits' guess (if n were near and all of them are still closer than every other
    sheep, they are the n nearest and it is the threshold itself)."""
    count, top, rest = 0, 0, INF_BITS
    for j in range(U.shape[1]):
        u = U[i, j]
        was = near[i, j] != 0
        count += was
        top = max(top, u if was else 0)
        rest = min(rest, INF_BITS if was else u)
    return count, top, rest


@njit(cache=True, inline="always")
def _neighbour_sums(A, work, i, n, clean):
    """The sums of the positions of the n sheep nearest to sheep i (itself excluded), as (x, y): divided by n,
    their centre of mass.

    Ties in distance go to lower indices, as a stable argsort would choose. near[i] marks the n sheep that were
    nearest to sheep i at the last call (none if unknown) and is updated. The n nearest now are those but for a
    few swapped with the nearest others: on a clean row the three largest distances of the marked and the
    three smallest of the rest (one pass, sim.extremes) give the threshold when at most two swapped, as they
    did on 99% of the driving rows' searches (a third of them with none, more than half with one); else a
    search starts from the marked's largest. The sum runs in index order over the sheep strictly inside the
    threshold, then over tied ones, so that it is the same sum, bit for bit, however the threshold was found.
    """
    N = A.shape[0]
    sx, sy = 0.0, 0.0
    if n == N - 1:  # every other sheep: no selection needed
        for j in range(N):
            if j != i:
                sx += A[j, 0]
                sy += A[j, 1]
        return sx, sy
    D2, U, near, buf = work.D2, work.bits, work.near, work.buf
    bx, by = work.terms[T_BX], work.terms[T_BY]
    # a clean row (no NaN, no infinity: every sheep left out adds exactly zero below)
    if clean:
        if D2.shape[1] % EXTREME_LANES == 0:  # always, with rows of whole vectors (terms_width)
            # last step's n nearest and the others: the n nearest now unless three or more swapped
            count, p1, p2, p3, o1, o2, o3 = near_extremes(D2[i], near[i])
            if (count == n) & (p3 <= o3):
                return _sums_within(A, D2, i, n, _swapped_threshold(p1, p2, p3, o1, o2, o3), near, bx, by)
        # no hint (an episode's first step in reach), or three or more swapped: search, on the row's bits
        count, top, rest = _near_bounds(U, near, i)
        threshold = top if (count == n) & (top < rest) else _threshold_bits(U, i, n - 1, top)
        if threshold != NOT_FOUND:
            return _sums_within(A, U, i, n, threshold, near, bx, by)
    # a row with NaN or infinity (a sheep lost to overflow: rare, and never worth a hint) walks up from 0
    threshold = _neighbour_threshold(D2, i, n - 1, 0.0, buf)
    count = 0
    for j in range(N):  # branch-free: with n near N/2 this test is a coin toss the predictor cannot learn
        inside = (D2[i, j] < threshold) & (j != i)
        sx += inside * A[j, 0]
        sy += inside * A[j, 1]
        near[i, j] = inside
        count += inside
    return _add_tied(A, D2, i, n, threshold, count, sx, sy, near)  # then the tied


# The reach test _reach works on lanes: a branch-free form of the exact test, with the root in every lane.
@njit(cache=True, error_model="numpy", _nrt=False)
def _reach(terms, s_x, s_y, r, r2_below, r2_above):
    """terms[T_REACH] = 1.0 for every sheep within r of the shepherd at (s_x, s_y), exactly (sqrt(q) <= r for
    the squared distance q), else 0.0; in one branch-free loop over whole vectors. r2_below < r^2 < r2_above
    by margins wider than rounding: q decides outside them, the root (sqrt is monotone) only between."""
    x, y, reach = terms[T_X], terms[T_Y], terms[T_REACH]
    for i in range(x.shape[0]):
        dx = x[i] - s_x
        dy = y[i] - s_y
        q = dx * dx + dy * dy
        within = (q <= r2_below) | ((q <= r2_above) & (math.sqrt(q) <= r))
        reach[i] = 1.0 if within else 0.0


# Coordinates within BOUNDED of the origin keep every squared distance finite (at most 8 BOUNDED^2, far below
# the largest double), so every row of D2 is clean and its pass need not count the finite distances.
BOUNDED = 1e150


@njit(cache=True, inline="always")
def _bounded(terms, N):
    """Whether every sheep's coordinates (terms' rows T_X, T_Y) lie within BOUNDED of the origin (NaN does not)."""
    inside = True
    for j in range(N):
        inside &= (abs(terms[T_X, j]) < BOUNDED) & (abs(terms[T_Y, j]) < BOUNDED)
    return inside


@njit(cache=True, inline="always")
def _distances_from(i, work, r_a2):
    """work.D2[i, j] = squared distance from sheep i to sheep j (+inf for j = i and for the columns past the N
    sheep), from the coordinates in work.terms; returns how many others are closer than r_a, the mask of them
    (sim.bits; only the first MASK_BITS sheep) and whether every distance of the row is finite (clean:
    _neighbour_sums may then work on bits). Row by row over contiguous arrays of whole vectors, so the loop
    vectorises without a scalar tail; (a - b)^2 = (b - a)^2 exactly, so D2 is symmetric. The +inf to itself
    is chosen in the loop, so that nothing is stored into the row after its vector stores and sheep i is
    neither counted nor in the mask (a lone sheep's row is then clean whatever its position: with n = 0 it is
    never searched)."""
    x, y, D2 = work.terms[T_X], work.terms[T_Y], work.D2
    xi, yi = x[i], y[i]
    N = D2.shape[0]
    close, finite, mask = 0, 0, np.int64(0)
    for j in range(D2.shape[1]):
        dx = xi - x[j]
        dy = yi - y[j]
        q = dx * dx + dy * dy
        q = q if (j < N) & (j != i) else np.inf
        D2[i, j] = q
        inside = q < r_a2
        close += inside
        mask |= np.int64(inside & (j < MASK_BITS)) << (j & (MASK_BITS - 1))
        finite += q < np.inf
    return close, mask, finite == N - 1


@njit(cache=True, inline="always")
def _distance_row(i, work, r_a2):
    """_distances_from for a flock of at most MASK_BITS sheep within BOUNDED (every row clean): the row, and the
    mask of the others closer than r_a, without the counts."""
    x, y, D2 = work.terms[T_X], work.terms[T_Y], work.D2
    xi, yi = x[i], y[i]
    N, W = D2.shape
    mask = np.int64(0)
    if W % CHUNK == 0:  # whole chunks: the row and its mask as vectors (sim.bits)
        row = D2[i]
        for c in range(0, W, CHUNK):
            mask |= distance_chunk(row, x, y, c, xi, yi, i, N, r_a2) << c
        return mask
    for j in range(W):
        dx = xi - x[j]
        dy = yi - y[j]
        q = dx * dx + dy * dy
        D2[i, j] = q if (j < N) & (j != i) else np.inf
    for j in range(W):
        mask |= np.int64(D2[i, j] < r_a2) << (j & (MASK_BITS - 1))
    return mask


@njit(cache=True, inline="always")
def _repulsion(A, i, D2, r_a2, mask):
    """The sum over sheep j closer than r_a of unit(A_i - A_j), in index order (the order of the sum). mask:
    those sheep, as _distances_from found them; a flock wider than MASK_BITS tests every sheep instead."""
    rx, ry = 0.0, 0.0
    if A.shape[0] <= MASK_BITS:
        while mask != 0:
            j = trailing_zeros(mask)
            mask &= mask - 1
            rx, ry = _repelled(A, i, j, D2[i, j], rx, ry)
        return rx, ry
    for j in range(A.shape[0]):
        if D2[i, j] < r_a2:
            rx, ry = _repelled(A, i, j, D2[i, j], rx, ry)
    return rx, ry


@njit(cache=True, inline="always")
def _repelled(A, i, j, q, rx, ry):
    """The sums rx, ry plus unit(A_i - A_j), whose squared length is q (nothing if the two coincide)."""
    d = math.sqrt(q)
    if d > 0.0:
        return rx + (A[i, 0] - A[j, 0]) / d, ry + (A[i, 1] - A[j, 1]) / d
    return rx, ry


@njit(cache=True, inline="always")
def _sums_by_reach(A, terms, work, n, r_a2):
    """The sums of sheep_step for a bounded flock of at most MASK_BITS sheep, the sheep within reach first and
    then the others, each in a loop of its own over the set bits of a mask: no branch per sheep on whether it
    is in reach (8.5 of 20 on the driving rows: a branch the predictor misses; 1.03-1.05x on the trained rows'
    rollouts, `curricc bench rollout`). Each sheep's sums are its own, so the order of the sheep changes no bit."""
    N = A.shape[0]
    D2, reach = work.D2, terms[T_REACH]
    in_reach = np.int64(0)
    for j in range(N):
        in_reach |= np.int64(reach[j] > 0.5) << j
    lcm = in_reach if n > 0 else np.int64(0)
    rest = ~lcm & ((np.int64(1) << N) - 1) if N < MASK_BITS else ~lcm
    while lcm != 0:
        i = trailing_zeros(lcm)
        lcm &= lcm - 1
        close_mask = _distance_row(i, work, r_a2)
        rx, ry = _repulsion(A, i, D2, r_a2, close_mask) if close_mask != 0 else (0.0, 0.0)
        sx, sy = _neighbour_sums(A, work, i, n, True)
        terms[T_RX, i] = rx
        terms[T_RY, i] = ry
        terms[T_SX, i] = sx
        terms[T_SY, i] = sy
    while rest != 0:
        i = trailing_zeros(rest)
        rest &= rest - 1
        close_mask = _distance_row(i, work, r_a2)
        rx, ry = _repulsion(A, i, D2, r_a2, close_mask) if close_mask != 0 else (0.0, 0.0)
        terms[T_RX, i] = rx
        terms[T_RY, i] = ry
        terms[T_SX, i] = 0.0
        terms[T_SY, i] = 0.0


# Called, not inlined: a flock wider than a mask or beyond BOUNDED is rare, and numba's inlining of a second
# copy of the neighbour search into sheep_step was half of the 35 s that inlining took of the step loop's
# compile (sim.rollout._steps). The calls of rare paths inside _sums_by_reach's loop stay inlined: as calls
# they cost 1-4% of a step on the four trained rows (`curricc bench rollout`).
@njit(cache=True)
def _sums_of_any_flock(A, terms, work, n, r_a2):
    """The sums of sheep_step for any flock: every sheep's row counted, the sheep in reach searched on bits
    when their row is clean, else on floats."""
    D2 = work.D2
    for i in range(A.shape[0]):
        count, close_mask, clean = _distances_from(i, work, r_a2)
        rx, ry = _repulsion(A, i, D2, r_a2, close_mask) if count > 0 else (0.0, 0.0)
        sx, sy = 0.0, 0.0
        if terms[T_REACH, i] > 0.5 and n > 0:
            sx, sy = _neighbour_sums(A, work, i, n, clean)
        terms[T_RX, i] = rx
        terms[T_RY, i] = ry
        terms[T_SX, i] = sx
        terms[T_SY, i] = sy


@njit(cache=True, inline="always")
def sheep_step(A, H, S, w, eps, step, A_out, H_out, work):
    """Move every sheep one step (Strömbom 2014): A, H -> A_out, H_out.

    A, H, A_out, H_out: (N, 2); S: (2,) shepherd position; w: packed world parameters; eps: (N, 3) of this
    step's noise as the step uses it, [cos, sin] of the drawn direction angle and the grazing uniform
    (sim.starts.noise_terms); work: the episode's SheepScratch (sheep_scratch; its near carries over).
    A sheep within r_s of the shepherd takes H' = h H + c C + rho_a Ra + rho_s Rs + e eps and steps delta
    along unit(H'). A sheep farther away grazes: it is still repelled by sheep closer than r_a, and with
    probability p it also takes a random step; H' = rho_a Ra (+ eps when it grazes), a step of delta along
    unit(H') if H' is not zero.

    In two halves: the sums of each sheep (its repulsion, its neighbours' positions) one sheep at a time,
    then the unit vectors and headings of every sheep in one loop (_headings). Their divisions and square
    roots are most of a step and are correctly rounded, so done for several sheep at once they are the same
    bits, at a fraction of the cost.
    """
    n, r_a2 = _sheep_terms(A, S, w, work.terms)
    if A.shape[0] <= MASK_BITS and _bounded(work.terms, A.shape[0]):
        _sums_by_reach(A, work.terms, work, n, r_a2)
    else:
        _sums_of_any_flock(A, work.terms, work, n, r_a2)
    _sheep_moves(A, H, S, w, eps, step, A_out, H_out, work.terms, n)


# numba inlines an inline="always" function afresh at every call site, and the sheep step is most of the
# rollout's compile: the callers whose speed one call a step does not change use this one, made of parts that
# the rollout compiles as functions of their own already (the grazing flock's compile: 25 s -> 6 s).
@njit(cache=True)
def sheep_step_called(A, H, S, w, eps, step, A_out, H_out, work):
    """sheep_step with the sums of any flock (_sums_of_any_flock, called, as a flock wider than a mask takes
    them): the same bits, for the grazing flock and the Gymnasium step. The rollout inlines sheep_step: called,
    a driving step took 1.04x as long."""
    n, r_a2 = _sheep_terms(A, S, w, work.terms)
    _sums_of_any_flock(A, work.terms, work, n, r_a2)
    _sheep_moves(A, H, S, w, eps, step, A_out, H_out, work.terms, n)


@njit(cache=True, inline="always")
def _sheep_terms(A, S, w, terms):
    """The first part of sheep_step: the sheep's coordinates in terms' rows and who is within r_s of the
    shepherd; returns (n, r_a^2)."""
    r_s = w[W_RS]
    # margins of 1e-15 are a few ulps: wider than the rounding of r_s^2, far narrower than any distance
    r_s2_below, r_s2_above = r_s * r_s * (1.0 - 1e-15), r_s * r_s * (1.0 + 1e-15)
    for j in range(A.shape[0]):
        terms[T_X, j] = A[j, 0]
        terms[T_Y, j] = A[j, 1]
    _reach(terms, S[0], S[1], r_s, r_s2_below, r_s2_above)
    return int(w[W_NN]), w[W_RA] * w[W_RA]


@njit(cache=True, inline="always")
def _sheep_moves(A, H, S, w, eps, step, A_out, H_out, terms, n):
    """The last part of sheep_step, once every sheep's sums are in terms: the headings (_headings) and the
    steps along them."""
    N = A.shape[0]
    for i in range(N):
        terms[T_HX, i] = H[i, 0]
        terms[T_HY, i] = H[i, 1]
        terms[T_EX, i] = eps[step, i, NOISE_COS]
        terms[T_EY, i] = eps[step, i, NOISE_SIN]
        terms[T_GRAZE, i] = eps[step, i, NOISE_GRAZE]
    _headings(terms, n, S[0], S[1], w)
    delta = w[W_DELTA]
    for i in range(N):
        ux, uy = terms[T_UX, i], terms[T_UY, i]
        H_out[i, 0] = ux
        H_out[i, 1] = uy
        A_out[i, 0] = A[i, 0] + delta * ux
        A_out[i, 1] = A[i, 1] + delta * uy


@njit(cache=True, inline="always")
def _unit_lanes(x, y):
    """_unit(x, y) without a branch, so that a loop of it vectorises: the same bits."""
    d = math.sqrt(x * x + y * y)
    pos = d > 0.0
    return (x / d) if pos else 0.0, (y / d) if pos else 0.0


# error_model="numpy": a division by zero gives inf or nan instead of raising, so no test guards each division
# and the loop vectorises (_unit_lanes never keeps such a quotient). _nrt=False: no reference counting (it
# allocates nothing), which would cost two atomic operations for each of the rows it takes as views.
@njit(cache=True, error_model="numpy", _nrt=False)
def _headings(terms, n, s_x, s_y, w):
    """The second half of sheep_step: each sheep's new heading unit(H') (rows T_UX, T_UY) from its sums and
    state (the other rows), as sheep_step says, in one branch-free loop over the sheep: both kinds of H' are
    computed and the sheep's own is kept. Rows, not (N, 2) arrays, so that the loop vectorises."""
    h, c, rho_a, rho_s, e, p = w[W_H], w[W_C], w[W_RHO_A], w[W_RHO_S], w[W_E], w[W_P]
    x, y, rx, ry, sx, sy = terms[T_X], terms[T_Y], terms[T_RX], terms[T_RY], terms[T_SX], terms[T_SY]
    reach, hx, hy, ex, ey, graze = terms[T_REACH], terms[T_HX], terms[T_HY], terms[T_EX], terms[T_EY], terms[T_GRAZE]
    ux, uy = terms[T_UX], terms[T_UY]
    lcm = n > 0
    for i in range(x.shape[0]):
        rax, ray = _unit_lanes(rx[i], ry[i])
        # within reach: h H + c C + rho_a Ra + rho_s Rs + e eps, C towards the LCM (none without neighbours)
        cx, cy = _unit_lanes(sx[i] / n - x[i], sy[i] / n - y[i])
        cx, cy = (cx, cy) if lcm else (0.0, 0.0)
        awx, awy = _unit_lanes(x[i] - s_x, y[i] - s_y)
        fx = h * hx[i] + c * cx + rho_a * rax + rho_s * awx + e * ex[i]
        fy = h * hy[i] + c * cy + rho_a * ray + rho_s * awy + e * ey[i]
        # out of reach: rho_a Ra, plus eps when it grazes
        gx, gy = rho_a * rax, rho_a * ray
        grazes = graze[i] < p
        gx, gy = (gx + ex[i], gy + ey[i]) if grazes else (gx, gy)
        near = reach[i] > 0.5
        ux[i], uy[i] = _unit_lanes(fx if near else gx, fy if near else gy)


@njit(cache=True)
def grazing_flock(sheep0, w, sheep_eps, A_out, H_out):
    """The flock's own trajectory, the shepherd out of reach: A_out[e, t], H_out[e, t] (E, T+1, N, 2) are the
    sheep and their headings after step t of episode e, from sheep0 (E, N, 2) and the steps' noise sheep_eps
    (E, T, N, 3).

    While no sheep is within r_s of the shepherd, a sheep's step does not depend on where the shepherd is, so
    every network's episode follows this trajectory, bit for bit, until its shepherd first comes within reach
    of a sheep: the rollout works it out once per episode instead of once per network (sim.rollout)."""
    E, N = sheep0.shape[0], sheep0.shape[1]
    # out of every sheep's reach: finite positions never come within a finite r_s of it (with an infinite r_s
    # every sheep is in reach of the real shepherd, and the rollout never uses this trajectory)
    far = np.full(2, np.inf)
    for e in range(E):
        work = sheep_scratch(N)
        A_out[e, 0] = sheep0[e]
        H_out[e, 0] = 0.0
        for t in range(1, A_out.shape[1]):
            sheep_step_called(A_out[e, t - 1], H_out[e, t - 1], far, w, sheep_eps[e], t - 1, A_out[e, t],
                              H_out[e, t], work)


@njit(cache=True, inline="always")
def shepherd_step(S, heading, speed, eps, step, w, S_out):
    """Move the shepherd: a step of speed * delta_s along unit((cos, sin)(heading) + e eps), where eps: (2,)
    is the step's noise direction, [cos, sin] of its drawn angle."""
    s = min(max(speed, 0.0), 1.0)
    if s > 0.0:
        dx = math.cos(heading) + w[W_E] * eps[step, 0]
        dy = math.sin(heading) + w[W_E] * eps[step, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if d > 0.0:
            S_out[0] = S[0] + s * w[W_DELTA_S] * dx / d
            S_out[1] = S[1] + s * w[W_DELTA_S] * dy / d
            return
    S_out[0] = S[0]
    S_out[1] = S[1]


# The flock's own part of a frame (_flock_features): the GCM, the furthest sheep's index and distance, the sum
# of the distances to the GCM, the collecting and driving points, f_N. It does not depend on the shepherd, so
# while the flock grazes out of reach it is worked out once per episode (flock_features) and read instead
# (write_frame_flock): the same numbers, from the same code.
FLOCK = 10


@njit(cache=True, inline="always")
def _flock_features(A, w):
    N = A.shape[0]
    gx, gy = 0.0, 0.0
    for i in range(N):
        gx += A[i, 0]
        gy += A[i, 1]
    gx /= N
    gy /= N
    far_i, far_d, spread = 0, -1.0, 0.0
    for i in range(N):
        d = math.sqrt((A[i, 0] - gx) ** 2 + (A[i, 1] - gy) ** 2)
        spread += d
        if d > far_d:
            far_i, far_d = i, d
    r_a = w[W_RA]
    # collecting point: r_a behind the furthest sheep, on the line from the GCM through it
    fx, fy = A[far_i, 0], A[far_i, 1]
    ux, uy = _unit(fx - gx, fy - gy)
    cx, cy = fx + r_a * ux, fy + r_a * uy
    # driving point: r_a sqrt(N) behind the GCM, on the side away from the goal
    ux, uy = _unit(gx - w[W_GOAL_X], gy - w[W_GOAL_Y])
    back = r_a * math.sqrt(N)
    return gx, gy, far_i, far_d, spread, cx, cy, gx + back * ux, gy + back * uy, w[W_FN]


@njit(cache=True, inline="always")
def _nearest(A, S):
    """The distance from the shepherd to the nearest sheep."""
    nearest2 = np.inf
    for i in range(A.shape[0]):
        q = (A[i, 0] - S[0]) ** 2 + (A[i, 1] - S[1]) ** 2
        if q < nearest2:
            nearest2 = q
    return math.sqrt(nearest2)  # the least root is the root of the least square: sqrt is monotone


@njit(cache=True, inline="always")
def write_frame(A, S, heading, speed, t, T, w, frame):
    """Fill a feature frame (sim.vocabulary) from the state after step t; its memory slots are left alone."""
    _fill_frame(A, S, heading, speed, t, T, w, frame, _flock_features(A, w))


@njit(cache=True, inline="always")
def write_frame_flock(A, S, heading, speed, t, T, w, frame, F):
    """write_frame with the flock's part given: F (FLOCK,), as flock_features wrote it for A. The same frame."""
    _fill_frame(A, S, heading, speed, t, T, w, frame,
                (F[0], F[1], int(F[2]), F[3], F[4], F[5], F[6], F[7], F[8], F[9]))


@njit(cache=True)
def flock_features(A, w, F_out):
    """F_out[e, t] = the flock's part (FLOCK,) of the frame of A[e, t], A: (E, T+1, N, 2) (grazing_flock)."""
    for e in range(A.shape[0]):
        for t in range(A.shape[1]):
            gx, gy, far_i, far_d, spread, cx, cy, dx, dy, f_N = _flock_features(A[e, t], w)
            F_out[e, t, 0], F_out[e, t, 1], F_out[e, t, 2], F_out[e, t, 3] = gx, gy, far_i, far_d
            F_out[e, t, 4], F_out[e, t, 5], F_out[e, t, 6] = spread, cx, cy
            F_out[e, t, 7], F_out[e, t, 8], F_out[e, t, 9] = dx, dy, f_N


@njit(cache=True, inline="always")
def _fill_frame(A, S, heading, speed, t, T, w, frame, flock):
    """The frame's slots from the state and the flock's part (flock: _flock_features' tuple)."""
    N = A.shape[0]
    gx, gy, far_i, far_d, spread, cx, cy, dx, dy, f_N = flock
    nearest = _nearest(A, S)
    frame[S_SHEPHERD] = S[0]
    frame[S_SHEPHERD + 1] = S[1]
    # the % is exact, and the identity on [0, 2 pi), where a network's heading already lies: skip its fmod
    frame[S_HEADING] = heading if 0.0 <= heading < TWO_PI else heading % TWO_PI
    frame[S_SPEED] = speed
    frame[S_GCM] = gx
    frame[S_GCM + 1] = gy
    frame[S_FURTHEST] = A[far_i, 0]
    frame[S_FURTHEST + 1] = A[far_i, 1]
    frame[S_FURTHEST_DIST] = far_d
    frame[S_COLLECT] = cx
    frame[S_COLLECT + 1] = cy
    frame[S_DRIVE] = dx
    frame[S_DRIVE + 1] = dy
    frame[S_GOAL] = w[W_GOAL_X]
    frame[S_GOAL + 1] = w[W_GOAL_Y]
    frame[S_FN] = f_N
    frame[S_FORCE] = 1.0 if nearest <= w[W_RS] else 0.0
    frame[S_NEAREST] = nearest
    frame[S_SPREAD] = spread / N
    frame[S_T] = t
    frame[S_TMAX] = T
    frame[S_N] = N
    frame[S_NN] = w[W_NN]
    frame[S_L] = w[W_L]
    frame[S_RA] = w[W_RA]
    frame[S_RS] = w[W_RS]
    frame[S_DELTA_S] = w[W_DELTA_S]
    frame[S_GOAL_RADIUS] = w[W_GOAL_RADIUS]


@njit(cache=True, inline="always")
def carry_memory(prev, cur):
    """The episode's memory slots of the frame after a step are those of the frame before it."""
    for k in range(S_MEMORY, prev.shape[0]):
        cur[k] = prev[k]


@njit(cache=True)
def noise_terms(sheep_noise, shepherd_noise, sheep_eps, shepherd_eps):
    """The drawn noise as the steps use it: sheep_noise (E, T, N, 2) of [angle, grazing uniform] ->
    sheep_eps (E, T, N, 3) of [cos, sin, uniform]; shepherd_noise (E, T) angles -> shepherd_eps (E, T, 2).
    The same math.cos and math.sin the steps called before, so the same bits."""
    E, T, N = sheep_noise.shape[0], sheep_noise.shape[1], sheep_noise.shape[2]
    for e in range(E):
        for t in range(T):
            for i in range(N):
                a = sheep_noise[e, t, i, 0]
                sheep_eps[e, t, i, NOISE_COS] = math.cos(a)
                sheep_eps[e, t, i, NOISE_SIN] = math.sin(a)
                sheep_eps[e, t, i, NOISE_GRAZE] = sheep_noise[e, t, i, 1]
            a = shepherd_noise[e, t]
            shepherd_eps[e, t, 0] = math.cos(a)
            shepherd_eps[e, t, 1] = math.sin(a)
