"""Pareto ranking: non-dominated fronts, crowding, thinning, and the 2-D hypervolume.

Convention: every objective is minimised (negate a fitness that is maximised). a dominates b when a <= b in
every objective and a < b in at least one; equal objective vectors do not dominate each other and share a
front. Two objectives are ranked in O(n log n) (a sweep over the lexicographic order with a binary search
over the fronts' last members, after Jensen, "Reducing the run-time complexity of multiobjective EAs: the
NSGA-II and other algorithms", IEEE TEC 2003); more objectives by Deb's fast non-dominated sort, O(M n^2).
Crowding is PDE's (Abbass, Sarker, Newton 2001): the mean distance to the two nearest neighbours in objective
space; NSGA-II's crowding distance (Deb et al. 2002) is here too for comparison.
"""

from __future__ import annotations

import bisect

import numpy as np


def dominates(a: np.ndarray, b: np.ndarray) -> bool:
    """True if objective vector a dominates b (minimisation)."""
    return bool(np.all(a <= b) and np.any(a < b))


def nondominated_ranks(objectives: np.ndarray) -> np.ndarray:
    """Front index of every point, (n,) int64, 0 = non-dominated. objectives: (n, M) to minimise."""
    f = np.asarray(objectives, dtype=np.float64)
    if f.ndim != 2:
        raise ValueError(f"objectives must be (n, M), got shape {f.shape}")
    if np.isnan(f).any():
        raise ValueError("objectives contain NaN")
    n, m = f.shape
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if m == 1:
        _, inverse = np.unique(f[:, 0], return_inverse=True)
        return inverse.astype(np.int64).ravel()
    if m == 2:
        return _ranks_2d(f)
    return _ranks_fast_sort(f)


def _ranks_2d(f: np.ndarray) -> np.ndarray:
    # Sweep in lexicographic (f0, f1) order. last_f1[k] is f1 of the last point put in front k; it is
    # non-decreasing in k, and a point (not equal to its predecessor) is dominated by front k's last member
    # iff last_f1[k] <= its f1, so its front is the first k with last_f1[k] > f1: a binary search.
    order = np.lexsort((f[:, 1], f[:, 0]))
    ranks = np.empty(len(f), dtype=np.int64)
    last_f1: list[float] = []
    prev = None
    for i in order:
        x0, x1 = f[i, 0], f[i, 1]
        if prev is not None and x0 == f[prev, 0] and x1 == f[prev, 1]:
            ranks[i] = ranks[prev]  # equal points share a front
        else:
            k = bisect.bisect_right(last_f1, x1)
            if k == len(last_f1):
                last_f1.append(x1)
            else:
                last_f1[k] = x1
            ranks[i] = k
        prev = i
    return ranks


def _ranks_fast_sort(f: np.ndarray) -> np.ndarray:
    # Deb et al. 2002: count, for every point, how many dominate it; peel the zero-count points front by front.
    le = np.all(f[:, None, :] <= f[None, :, :], axis=2)
    lt = np.any(f[:, None, :] < f[None, :, :], axis=2)
    dom = le & lt  # dom[i, j]: i dominates j
    count = dom.sum(axis=0)
    ranks = np.full(len(f), -1, dtype=np.int64)
    current = np.flatnonzero(count == 0)
    k = 0
    while len(current):
        ranks[current] = k
        count = count - dom[current].sum(axis=0)
        count[ranks >= 0] = -1
        current = np.flatnonzero(count == 0)
        k += 1
    return ranks


def fronts(ranks: np.ndarray) -> list[np.ndarray]:
    """Indices of each front, best first, each in increasing index order."""
    if len(ranks) == 0:
        return []
    return [np.flatnonzero(ranks == k) for k in range(int(ranks.max()) + 1)]


def normalise(objectives: np.ndarray) -> np.ndarray:
    """Scale every objective to [0, 1] by its range over the points (a constant objective becomes 0)."""
    f = np.asarray(objectives, dtype=np.float64)
    lo = f.min(axis=0)
    span = f.max(axis=0) - lo
    return (f - lo) / np.where(span > 0, span, 1.0)


def _distances(f: np.ndarray) -> np.ndarray:
    d = np.sqrt(((f[:, None, :] - f[None, :, :]) ** 2).sum(axis=2))
    np.fill_diagonal(d, np.inf)
    return d


def _mean_two_nearest(d: np.ndarray) -> np.ndarray:
    if d.shape[0] < 2:
        return np.full(d.shape[0], np.inf)
    k = min(2, d.shape[0] - 1)
    return np.sort(d, axis=1)[:, :k].mean(axis=1)


def pde_crowding(objectives: np.ndarray) -> np.ndarray:
    """PDE 2001 crowding of each point: mean Euclidean distance to its two nearest neighbours in objective
    space (to its one neighbour if there are two points; inf for a single point). Small = crowded."""
    return _mean_two_nearest(_distances(np.asarray(objectives, dtype=np.float64)))


def crowding_distance(objectives: np.ndarray) -> np.ndarray:
    """NSGA-II crowding distance (Deb et al. 2002): sum over objectives of the normalised gap between each
    point's neighbours in that objective's order; boundary points get inf. Large = isolated."""
    f = np.asarray(objectives, dtype=np.float64)
    n, m = f.shape
    dist = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for j in range(m):
        order = np.argsort(f[:, j], kind="stable")
        span = f[order[-1], j] - f[order[0], j]
        dist[order[0]] = dist[order[-1]] = np.inf
        if span > 0:
            dist[order[1:-1]] += (f[order[2:], j] - f[order[:-2], j]) / span
    return dist


def thin_by_crowding(objectives: np.ndarray, keep: int, removable: np.ndarray | None = None,
                     scale: bool = True) -> np.ndarray:
    """Indices (increasing) of the points left after removing the most crowded one at a time (PDE 2001),
    crowding recomputed after every removal, until `keep` remain. Only points with removable[i] may go
    (default all). scale: measure distances on objectives normalised to [0, 1] over all the points (our
    choice: fitness and hidden-unit counts have unrelated units). Ties go to the lowest index."""
    f = np.asarray(objectives, dtype=np.float64)
    n = len(f)
    removable = np.ones(n, dtype=bool) if removable is None else np.asarray(removable, dtype=bool).copy()
    d = _distances(normalise(f) if scale else f)
    alive = np.ones(n, dtype=bool)
    while alive.sum() > keep and (removable & alive).any():
        sub = np.flatnonzero(alive)
        crowd = _mean_two_nearest(d[np.ix_(sub, sub)])
        crowd[~removable[sub]] = np.inf
        alive[sub[int(np.argmin(crowd))]] = False
    return np.flatnonzero(alive)


def hypervolume_2d(objectives: np.ndarray, reference) -> float:
    """Area dominated by the points and bounded by the reference point (both objectives minimised).
    Points not strictly better than the reference in both objectives add nothing."""
    f = np.asarray(objectives, dtype=np.float64).reshape(-1, 2)
    r0, r1 = float(reference[0]), float(reference[1])
    f = f[(f[:, 0] < r0) & (f[:, 1] < r1)]
    if len(f) == 0:
        return 0.0
    f = f[np.lexsort((f[:, 1], f[:, 0]))]
    area, best1 = 0.0, r1
    for x0, x1 in f:
        if x1 < best1:
            area += (r0 - x0) * (best1 - x1)
            best1 = x1
    return float(area)


def igd(objectives: np.ndarray, true_front: np.ndarray) -> float:
    """Inverted generational distance: the mean, over the points of the true front, of the Euclidean distance
    to the nearest obtained point."""
    f = np.asarray(objectives, dtype=np.float64)
    t = np.asarray(true_front, dtype=np.float64)
    d = np.sqrt(((t[:, None, :] - f[None, :, :]) ** 2).sum(axis=2))
    return float(d.min(axis=1).mean())
