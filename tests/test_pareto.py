"""Pareto ranking against brute force on random sets with ties; crowding, thinning and hypervolume."""

import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curricdsl.learn.pareto import (
    crowding_distance,
    dominates,
    fronts,
    hypervolume_2d,
    igd,
    nondominated_ranks,
    pde_crowding,
    thin_by_crowding,
)


def brute_ranks(f: np.ndarray) -> np.ndarray:
    """Peel fronts: a point is in the current front if no remaining point dominates it."""
    n = len(f)
    ranks = np.full(n, -1)
    remaining = set(range(n))
    k = 0
    while remaining:
        front = [i for i in remaining if not any(dominates(f[j], f[i]) for j in remaining if j != i)]
        for i in front:
            ranks[i] = k
        remaining -= set(front)
        k += 1
    return ranks


def brute_thin(f: np.ndarray, keep: int, removable: np.ndarray) -> list[int]:
    f = (f - f.min(axis=0)) / np.where(np.ptp(f, axis=0) > 0, np.ptp(f, axis=0), 1.0)
    alive = list(range(len(f)))
    while len(alive) > keep and any(removable[i] for i in alive):
        best, best_c = None, np.inf
        for i in alive:
            if not removable[i]:
                continue
            d = sorted(np.linalg.norm(f[i] - f[j]) for j in alive if j != i)
            c = np.mean(d[:2]) if d else np.inf
            if c < best_c:
                best, best_c = i, c
        alive.remove(best)
    return alive


def brute_hypervolume(f: np.ndarray, ref) -> float:
    """Exact area of the union of the boxes [f, ref] on the grid of their coordinates."""
    f = f[(f[:, 0] < ref[0]) & (f[:, 1] < ref[1])]
    xs = np.unique(np.append(f[:, 0], ref[0]))
    ys = np.unique(np.append(f[:, 1], ref[1]))
    area = 0.0
    for i in range(len(xs) - 1):
        for j in range(len(ys) - 1):
            if np.any((f[:, 0] <= xs[i]) & (f[:, 1] <= ys[j])):
                area += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j])
    return area


def tied_sets(m: int):
    """Objective sets on a coarse integer grid, so equal values (and equal points) are common."""
    return st.integers(1, 40).flatmap(
        lambda n: st.lists(st.lists(st.integers(0, 5), min_size=m, max_size=m), min_size=n, max_size=n)
    ).map(lambda rows: np.array(rows, dtype=np.float64))


@settings(max_examples=150, deadline=None)
@given(tied_sets(2))
def test_two_objective_ranks_match_brute_force(f):
    assert np.array_equal(nondominated_ranks(f), brute_ranks(f))


@settings(max_examples=80, deadline=None)
@given(tied_sets(3))
def test_three_objective_ranks_match_brute_force(f):
    assert np.array_equal(nondominated_ranks(f), brute_ranks(f))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 60))
def test_fitness_and_hidden_units_with_ties(seed, n):
    rng = np.random.default_rng(seed)
    fitness = np.round(rng.normal(size=n), 1)  # rounded: equal fitness values too
    hidden = rng.integers(0, 6, size=n)
    f = np.column_stack([-fitness, hidden])
    ranks = nondominated_ranks(f)
    assert np.array_equal(ranks, brute_ranks(f))
    front0 = fronts(ranks)[0]
    assert all(not dominates(f[j], f[i]) for i in front0 for j in range(n))


def test_equal_points_share_a_front_and_one_objective():
    f = np.array([[1.0, 1.0], [1.0, 1.0], [0.0, 2.0], [2.0, 2.0]])
    assert list(nondominated_ranks(f)) == [0, 0, 0, 1]
    assert list(nondominated_ranks(np.array([[3.0], [1.0], [1.0], [2.0]]))) == [2, 0, 0, 1]
    assert [list(x) for x in fronts(np.array([1, 0, 1, 2]))] == [[1], [0, 2], [3]]
    with pytest.raises(ValueError):
        nondominated_ranks(np.array([[np.nan, 1.0]]))


def test_two_objective_sort_scales_like_n_log_n():
    rng = np.random.default_rng(0)
    f = rng.random((50_000, 2))
    started = time.perf_counter()
    ranks = nondominated_ranks(f)
    assert time.perf_counter() - started < 5.0  # the O(M n^2) sort would need 2.5e9 comparisons
    sample = rng.choice(len(f), 300, replace=False)
    for i in sample:  # spot check: some point of the front before dominates it
        if ranks[i] > 0:
            better = f[ranks == ranks[i] - 1]
            assert np.any(np.all(better <= f[i], axis=1) & np.any(better < f[i], axis=1))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 12))
def test_pde_crowding_is_mean_distance_to_two_nearest(seed, n):
    f = np.random.default_rng(seed).integers(0, 4, size=(n, 2)).astype(float)
    c = pde_crowding(f)
    for i in range(n):
        d = sorted(np.linalg.norm(f[i] - f[j]) for j in range(n) if j != i)
        expect = np.mean(d[:2]) if d else np.inf
        assert c[i] == pytest.approx(expect)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 25), st.integers(1, 8))
def test_thinning_matches_brute_force(seed, n, keep):
    rng = np.random.default_rng(seed)
    f = np.column_stack([rng.random(n), rng.integers(0, 5, n)])
    removable = rng.random(n) < 0.7
    kept = thin_by_crowding(f, keep, removable)
    assert list(kept) == sorted(brute_thin(f, keep, removable))
    assert len(kept) == min(n, max(keep, int((~removable).sum())))
    assert np.all(np.isin(np.flatnonzero(~removable), kept))


def test_thinning_removes_the_crowded_middle_first():
    f = np.array([[0.0, 1.0], [0.5, 0.5], [0.51, 0.49], [1.0, 0.0]])
    assert list(thin_by_crowding(f, 3)) in ([0, 2, 3], [0, 1, 3])


def test_nsga2_crowding_distance():
    f = np.array([[0.0, 1.0], [0.2, 0.7], [0.5, 0.5], [1.0, 0.0]])
    d = crowding_distance(f)
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx(0.5 / 1.0 + 0.5 / 1.0)
    assert d[2] == pytest.approx(0.8 + 0.7)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 15))
def test_hypervolume_matches_brute_force(seed, n):
    rng = np.random.default_rng(seed)
    f = np.round(rng.random((n, 2)) * 1.3, 2)  # some points beyond the reference point, some ties
    ref = (1.1, 1.1)
    assert hypervolume_2d(f, ref) == pytest.approx(brute_hypervolume(f, ref), abs=1e-12)


def test_hypervolume_and_igd_of_known_fronts():
    assert hypervolume_2d(np.array([[0.0, 0.0]]), (1.0, 2.0)) == 2.0
    assert hypervolume_2d(np.array([[0.5, 0.5], [0.5, 0.5]]), (1.0, 1.0)) == 0.25
    t = np.array([[0.0, 1.0], [1.0, 0.0]])
    assert igd(t, t) == 0.0
    assert igd(np.array([[0.0, 1.0]]), t) == pytest.approx(np.sqrt(2) / 2)
