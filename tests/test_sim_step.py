"""The numba world step and feature frame agree with the plain-numpy reference given the same draws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from sim import reference
from sim.bits import distance_chunk, inside_chunk, popcount, trailing_zeros
from sim.extremes import near_extremes
from sim.settings import WorldSettings
from sim.vocabulary import BY_NAME, FRAME_SIZE
from sim.world import TERMS, SheepScratch, noise_terms, sheep_step, shepherd_step, write_frame


# The kernels under hypothesis, jitted once at module level: a function jitted inside an example compiles
# afresh in every example.
@njit
def _trailing_zeros_in_numba(v):
    return trailing_zeros(v)


@njit
def _distance_chunk_in_numba(out, x, y, start, xi, yi, i, N, bound):
    return distance_chunk(out, x, y, start, xi, yi, i, N, bound)


@njit
def _inside_chunk_in_numba(row, marks, start, threshold):
    return inside_chunk(row, marks, start, threshold)


@njit
def _popcount_in_numba(x):
    return popcount(x)


@njit
def _near_extremes_in_numba(row, marks):
    return near_extremes(row, marks)


def _eps(noise):
    """The sheep noise of one step, (N, 2) of [angle, uniform], as the step takes it: (1, N, 3)."""
    N = noise.shape[0]
    eps, unused = np.empty((1, 1, N, 3)), np.empty((1, 1, 2))
    noise_terms(np.ascontiguousarray(noise).reshape(1, 1, N, 2), np.zeros((1, 1)), eps, unused)
    return eps[0]


def _numba_step(A, H, S, w, noise, hint=None, width=None):
    """sheep_step on fresh work arrays, `width` columns wide (default N; terms' columns past N full of NaN),
    with `hint` as who was near whom (SheepScratch.near, (N, N); none by default)."""
    N = A.shape[0]
    W = N if width is None else width
    A2, H2 = np.empty_like(A), np.empty_like(H)
    near = np.zeros((N, W), dtype=np.int64)
    if hint is not None:
        near[:, :N] = hint
    D2 = np.full((N, W), np.nan)
    terms = np.full((TERMS, W), np.nan)
    work = SheepScratch(D2, D2.view(np.int64), np.empty(N), near, terms)
    sheep_step(A, H, S, w, _eps(noise), 0, A2, H2, work)
    return A2, H2


def _random_state(rng, N, spread):
    A = rng.uniform(0, spread, (N, 2))
    H = rng.normal(size=(N, 2))
    H /= np.linalg.norm(H, axis=1, keepdims=True)
    noise = np.column_stack([rng.uniform(0, 2 * np.pi, N), rng.uniform(0, 1, N)])
    return A, H, noise


@settings(max_examples=60, deadline=None)
@given(N=st.integers(1, 30), n_frac=st.floats(0, 1), spread=st.sampled_from([3.0, 20.0, 150.0]),
       seed=st.integers(0, 2**31), shepherd_far=st.booleans(), p=st.sampled_from([0.05, 0.5]))
def test_sheep_step_matches_reference(N, n_frac, spread, seed, shepherd_far, p):
    rng = np.random.default_rng(seed)
    n = min(N - 1, int(n_frac * N))
    world = WorldSettings(N=N, n=n, p=p, r_s=40.0)
    A, H, noise = _random_state(rng, N, spread)
    S = np.array([500.0, 500.0]) if shepherd_far else rng.uniform(0, spread, 2)
    want_A, want_H = reference.sheep_step(A, H, S, world.packed(), noise)
    # the hints of who was near whom only speed the selection up: none, right and wrong hints agree, bit for bit
    steps = []
    for hint in (None, _nearest_sets(A, n), rng.integers(0, 2, (N, N)), np.ones((N, N), dtype=np.int64)):
        got_A, got_H = _numba_step(A, H, S, world.packed(), noise, hint)
        np.testing.assert_allclose(got_A, want_A, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got_H, want_H, rtol=0, atol=1e-12)
        steps.append(np.array([got_A, got_H]).tobytes())
    assert len(set(steps)) == 1


@settings(max_examples=40, deadline=None)
@given(N=st.integers(1, 40), n_frac=st.floats(0, 1), spread=st.sampled_from([3.0, 20.0]),
       seed=st.integers(0, 2**31), p=st.sampled_from([0.05, 0.5]))
def test_the_called_sheep_step_is_the_inlined_one(N, n_frac, spread, seed, p):
    """sheep_step_called (the grazing flock's and the Gymnasium step's, with the sums of any flock) moves the
    flock as the rollout's inlined sheep_step does, bit for bit, step after step (who was near whom carried
    over), in reach of the shepherd and out of it."""
    from sim.world import sheep_scratch, sheep_step_called

    rng = np.random.default_rng(seed)
    world = WorldSettings(N=N, n=min(N - 1, int(n_frac * N)), p=p, r_s=10.0)
    A, H, _ = _random_state(rng, N, spread)
    eps = _eps(np.column_stack([rng.uniform(0, 2 * np.pi, N), rng.uniform(0, 1, N)]))
    S = rng.uniform(0, spread, 2)
    states = []
    for step_fn in (sheep_step, sheep_step_called):
        a, h, work = A.copy(), H.copy(), sheep_scratch(N)
        a2, h2, trail = np.empty_like(a), np.empty_like(h), []
        for _ in range(6):
            step_fn(a, h, S, world.packed(), eps, 0, a2, h2, work)
            a, a2, h, h2 = a2, a, h2, h
            trail.append(np.array([a, h]).tobytes() + work.near.tobytes())
        states.append(trail)
    assert states[0] == states[1]


def _nearest_sets(A, n):
    """(N, N) int64: row i marks the n sheep nearest to sheep i (itself excluded), lower indices first on ties,
    as a stable argsort chooses."""
    N = A.shape[0]
    D2 = ((A[:, None, :] - A[None, :, :]) ** 2).sum(-1) + np.diag(np.full(N, np.inf))
    sets = np.zeros((N, N), dtype=np.int64)
    np.put_along_axis(sets, np.argsort(D2, axis=1, kind="stable")[:, :n], 1, axis=1)
    return sets


def test_sheep_step_ties_in_distance_choose_the_lower_index():
    # a lattice makes many neighbours equidistant: the LCM must pick the same n as a stable argsort
    xs, ys = np.meshgrid(np.arange(5.0), np.arange(5.0))
    A = np.column_stack([xs.ravel(), ys.ravel()]) * 3.0
    N = A.shape[0]
    for n in (1, 3, 4, 7, 12, N - 1):
        world = WorldSettings(N=N, n=n, r_a=0.5)
        H = np.zeros_like(A)
        noise = np.zeros((N, 2))
        S = np.array([6.0, -3.0])
        got, _ = _numba_step(A, H, S, world.packed(), noise)
        want, _ = reference.sheep_step(A, H, S, world.packed(), noise)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_grazing_sheep_move_only_when_repelled_or_grazing():
    world = WorldSettings(N=3, n=1, r_s=10.0, p=0.05)
    A = np.array([[100.0, 100.0], [100.5, 100.0], [130.0, 130.0]])
    noise = np.array([[0.0, 0.9], [0.0, 0.9], [1.0, 0.9]])  # nobody grazes (u > p)
    got, _ = _numba_step(A, np.zeros_like(A), np.array([0.0, 0.0]), world.packed(), noise)
    assert got[0, 0] < 100.0 and got[1, 0] > 100.5  # the close pair repel each other along x
    np.testing.assert_array_equal(got[2], A[2])  # the lone far sheep stands still
    noise[2, 1] = 0.01  # now it grazes, a step of delta in its noise direction
    got, _ = _numba_step(A, np.zeros_like(A), np.array([0.0, 0.0]), world.packed(), noise)
    np.testing.assert_allclose(got[2], A[2] + [np.cos(1.0), np.sin(1.0)], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(heading=st.floats(-10, 10), speed=st.floats(-1, 2), angle=st.floats(0, 2 * np.pi))
def test_shepherd_step_matches_reference(heading, speed, angle):
    w = WorldSettings().packed()
    S = np.array([3.0, 4.0])
    got = np.empty(2)
    eps = np.array([[np.cos(angle), np.sin(angle)]])
    shepherd_step(S, heading, speed, eps, 0, w, got)
    np.testing.assert_allclose(got, reference.shepherd_step(S, heading, speed, angle, w), atol=1e-12)
    assert np.hypot(*(got - S)) <= WorldSettings().delta_s + 1e-12


@settings(max_examples=40, deadline=None)
@given(N=st.integers(1, 25), seed=st.integers(0, 2**31))
def test_frame_matches_reference(N, seed):
    rng = np.random.default_rng(seed)
    world = WorldSettings(N=N, n=max(0, N - 1) // 2, goal_x=rng.uniform(-10, 10), goal_y=rng.uniform(-10, 10))
    A = rng.uniform(0, 150, (N, 2))
    S = rng.uniform(0, 150, 2)
    got = np.zeros(FRAME_SIZE)  # the memory slots are the rollout's, not write_frame's
    write_frame(A, S, 7.0, 0.25, 12, 500, world.packed(), got)
    want = reference.frame(A, S, 7.0, 0.25, 12, 500, world.packed())
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert got[BY_NAME["f_N"].slots[0]] == pytest.approx(world.f_N)


def test_collect_and_drive_points_lie_behind_the_flock():
    world = WorldSettings(N=2, n=1)
    A = np.array([[50.0, 50.0], [60.0, 50.0]])
    frame = np.empty(FRAME_SIZE)
    write_frame(A, np.zeros(2), 0.0, 0.0, 0, 10, world.packed(), frame)
    get = lambda name: frame[list(BY_NAME[name].slots)]  # noqa: E731
    np.testing.assert_allclose(get("gcm"), [55.0, 50.0])
    assert get("furthest_dist")[0] == pytest.approx(5.0)
    # the collecting point is r_a beyond the furthest sheep, away from the GCM
    far = get("furthest")
    assert np.hypot(*(get("collect_point") - far)) == pytest.approx(world.r_a)
    assert np.hypot(*(get("collect_point") - get("gcm"))) == pytest.approx(5.0 + world.r_a)
    # the driving point is r_a sqrt(N) behind the GCM, on the far side from the goal at the origin
    drive = get("drive_point")
    assert np.hypot(*drive) == pytest.approx(np.hypot(55.0, 50.0) + world.r_a * np.sqrt(2))


@pytest.mark.parametrize(
    "field, kwargs",
    [("N", {"N": 0}), ("n", {"N": 10, "n": 10}), ("r_a", {"r_a": -1.0}), ("r_s", {"r_s": -2.0}),
     ("p", {"p": 1.5})],
)
def test_invalid_settings_are_rejected_naming_the_field(field, kwargs):
    from pydantic import ValidationError

    with pytest.raises(ValidationError) as err:
        WorldSettings(**kwargs)
    assert field in str(err.value)


def test_every_setting_is_described():
    for name, field in WorldSettings.model_fields.items():
        assert field.description, f"WorldSettings.{name} has no description"


@settings(max_examples=200, deadline=None)
@given(values=st.lists(st.integers(0, 6) | st.floats(0, 100), min_size=2, max_size=40), data=st.data())
def test_neighbour_threshold_is_exact_whatever_the_guess(values, data):
    from sim.world import _neighbour_threshold

    # row 0 of D2 holds sheep 0's squared distances to the others, +inf to itself, as sheep_step leaves it
    x = np.array(values, dtype=np.float64)
    D2 = np.zeros((x.size + 1, x.size + 1))
    D2[0, 0], D2[0, 1:] = np.inf, x
    k = data.draw(st.integers(0, x.size - 1))
    guess = data.draw(st.sampled_from([0.0, -1.0, 1e-9, 3.0, 50.0, 1e9]) | st.sampled_from(list(x)))
    assert _neighbour_threshold(D2, 0, k, guess, np.empty(x.size + 1)) == np.sort(x)[k]


def _bits(x) -> int:
    return int(np.float64(x).view(np.int64))


@settings(max_examples=300, deadline=None)
@given(values=st.lists(st.integers(0, 6) | st.floats(0, 100) | st.just(np.inf), min_size=2, max_size=40),
       data=st.data())
def test_threshold_on_bits_is_the_threshold(values, data):
    # a row without NaN, as the step sees it (+inf to itself), and the guesses the step makes: 0 or an entry
    from sim.world import _neighbour_threshold, _threshold_bits

    x = np.array(values, dtype=np.float64)
    D2 = np.zeros((x.size + 1, x.size + 1))
    D2[0, 0], D2[0, 1:] = np.inf, x
    k = data.draw(st.integers(0, x.size - 1))
    guess = data.draw(st.just(0.0) | st.sampled_from(list(x)))
    want = _neighbour_threshold(D2, 0, k, guess, np.empty(x.size + 1))
    assert _threshold_bits(D2.view(np.int64), 0, k, _bits(guess)) == _bits(want)
    # the row as sheep_step keeps it, in whole vectors: the columns past the sheep hold +inf
    wide = np.hstack([D2, np.full((D2.shape[0], data.draw(st.integers(1, 9))), np.inf)])
    assert _threshold_bits(wide.view(np.int64), 0, k, _bits(guess)) == _bits(want)


@settings(max_examples=300, deadline=None)
@given(N=st.integers(2, 24), data=st.data())
def test_neighbour_sums_on_bits_are_the_float_sums(N, data):
    # sheep on a small lattice tie in distance often; both paths give the same sums and n-th neighbour. A
    # sheep at infinity or NaN makes the rows unclean (0 * inf is NaN in the float path's sum), and the step
    # then takes the float path
    from sim.world import _distances_from, _neighbour_sums, sheep_scratch

    cells = st.integers(0, 4).map(float) | st.floats(-50, 50)
    A = np.array(data.draw(st.lists(st.tuples(cells, cells), min_size=N, max_size=N)), dtype=np.float64)
    lost = data.draw(st.none() | st.integers(0, N - 1))
    if lost is not None:
        A[lost] = data.draw(st.sampled_from([(np.inf, 0.0), (-np.inf, np.inf), (np.nan, 1.0)]))
    n = data.draw(st.integers(1, N - 1))
    work = sheep_scratch(N)
    work.terms[0, :N], work.terms[1, :N] = A[:, 0], A[:, 1]  # the rows T_X, T_Y
    with np.errstate(invalid="ignore"):  # a lost sheep's distances
        nearest = _nearest_sets(A, n)
    for i in range(N):
        _, _, clean = _distances_from(i, work, 4.0)
        assert clean == (lost is None)
        # any hint: random marks, n random others, the n nearest themselves (no search), or them with one to
        # four swapped for others (up to two settle the threshold from the extremes, more search)
        kind = data.draw(st.sampled_from(["random", "n others", "nearest", "swapped"]))
        if kind == "random":
            hint = np.array(data.draw(st.lists(st.integers(0, 1), min_size=N, max_size=N)))
        elif kind == "n others":
            hint = np.zeros(N, dtype=np.int64)
            hint[data.draw(st.permutations([j for j in range(N) if j != i]))[:n]] = 1
        else:
            hint = nearest[i].copy()
            for _ in range(data.draw(st.integers(1, 4)) if kind == "swapped" else 0):
                ins, outs = list(np.flatnonzero(hint)), [j for j in range(N) if j != i and not hint[j]]
                if ins and outs:
                    hint[data.draw(st.sampled_from(ins))] = 0
                    hint[data.draw(st.sampled_from(outs))] = 1
        work.near[i, :N] = hint
        on_bits = _neighbour_sums(A, work, i, n, clean)
        near_bits = work.near[i].copy()
        work.near[i, :N] = hint
        on_floats = _neighbour_sums(A, work, i, n, False)
        assert np.array(on_bits).tobytes() == np.array(on_floats).tobytes()
        assert (near_bits == work.near[i]).all()
        if clean and n < N - 1:  # the hint left for the next step: the n nearest, whatever the hint was (with
            # every other sheep taken there is nothing to select, and no hint is kept)
            assert (near_bits[:N] == _nearest_sets(A, n)[i]).all() and not near_bits[N:].any()


@settings(max_examples=40, deadline=None)
@given(N=st.integers(1, 30), seed=st.integers(0, 2**31), spread=st.sampled_from([3.0, 20.0]),
       extra=st.integers(1, 17))
def test_sheep_step_reads_no_column_of_terms_past_the_sheep(N, seed, spread, extra):
    # terms is wider than N in a run (whole vectors); the columns past N hold NaN here and change nothing
    from sim.world import LANES, terms_width

    rng = np.random.default_rng(seed)
    world = WorldSettings(N=N, n=max(0, N // 2), r_s=10.0)
    A, H, noise = _random_state(rng, N, spread)
    S = rng.uniform(0, spread, 2)
    want = _numba_step(A, H, S, world.packed(), noise)
    assert terms_width(N) % LANES == 0 and terms_width(N) >= N
    for width in (terms_width(N), N + extra):
        got = _numba_step(A, H, S, world.packed(), noise, width=width)
        assert np.array(got).tobytes() == np.array(want).tobytes()


def test_neighbour_threshold_ends_on_a_row_with_nan():
    from sim.world import _neighbour_threshold

    D2 = np.zeros((4, 4))
    D2[0] = [np.inf, np.nan, 2.0, np.nan]
    for guess in (0.0, 1.0, 5.0):  # it returns (whatever a quickselect gives) instead of walking for ever
        _neighbour_threshold(D2, 0, 1, guess, np.empty(4))


def test_the_packed_f_N_is_the_frames_old_pow_bit_for_bit():
    # the frame reads f_N from the packed world instead of working out r_a N^(2/3) each step: the same pow
    from numba import njit

    @njit
    def in_numba(r_a, N):
        return r_a * N ** (2.0 / 3.0)

    from sim.settings import P

    for N in range(1, 1001):
        for r_a in (0.0, 0.5, 2.0, 3.7, 1e3):
            w = WorldSettings(N=N, n=0, r_a=r_a).packed()
            assert w[P["f_N"]] == in_numba(r_a, np.int64(N)), (N, r_a)


@settings(max_examples=200, deadline=None)
@given(x=st.integers(-(2**63), 2**63 - 1).filter(lambda v: v != 0))
def test_trailing_zeros_is_the_index_of_the_lowest_set_bit(x):
    assert _trailing_zeros_in_numba(np.int64(x)) == ((x & -x).bit_length() - 1)


@settings(max_examples=150, deadline=None)
@given(N=st.integers(2, 64), data=st.data())
def test_sheep_inside_a_threshold_by_mask_are_the_gathered_ones(N, data):
    # the walk over a mask's bits (flocks of up to 64 sheep) and the gather (wider flocks) take the same sheep,
    # sum them in the same order, and note the same lowest tied sheep; lattice cells tie often. The threshold
    # is one of the row's finite distances, as on a clean row; the mask's pass also reads the columns past the
    # flock (+inf, as sheep_step keeps them), on the row's bits or on its distances
    from sim.world import _inside_by_mask, _inside_gathered, sheep_scratch

    cells = st.integers(0, 4).map(float) | st.floats(-50, 50)
    A = np.array(data.draw(st.lists(st.tuples(cells, cells), min_size=N, max_size=N)), dtype=np.float64)
    i = data.draw(st.integers(0, N - 1))
    D2 = ((A - A[i]) ** 2).sum(axis=1)
    D2[i] = np.inf
    U = D2.view(np.int64).reshape(1, N).repeat(N, axis=0)  # row i is the one read
    threshold = data.draw(st.sampled_from(sorted(set(U[i, np.arange(N) != i].tolist()))))
    work = sheep_scratch(N)
    near_gathered = np.zeros_like(work.near)
    gathered = _inside_gathered(A, U, i, threshold, near_gathered, work.terms[0], work.terms[1])
    wide = np.hstack([D2.reshape(1, N).repeat(N, axis=0), np.full((N, work.near.shape[1] - N), np.inf)])
    for M, t in ((U, threshold), (wide, float(np.int64(threshold).view(np.float64))),
                 (np.ascontiguousarray(wide.view(np.int64)), threshold)):
        near_mask = np.zeros_like(work.near)
        by_mask = _inside_by_mask(A, M, i, t, near_mask)
        assert np.array(by_mask).tobytes() == np.array(gathered).tobytes()
        assert (near_mask == near_gathered).all()
    inside = [j for j in range(N) if j != i and U[i, j] < threshold]
    assert by_mask[0] == len(inside) and (near_mask[i, :N] == np.isin(np.arange(N), inside)).all()


@settings(max_examples=100, deadline=None)
@given(N=st.integers(1, 80), seed=st.integers(0, 2**31), spread=st.sampled_from([3.0, 8.0, 30.0]))
def test_the_repulsion_by_mask_is_the_sum_in_index_order(N, seed, spread):
    # sheep closer than r_a as _distances_from marks them, then summed over the mask's bits (up to 64 sheep) or by
    # testing every sheep (wider): plain Python's sum over them in index order, bit for bit (sqrt and / are
    # correctly rounded in both)
    from sim.world import _distances_from, _repulsion, sheep_scratch

    rng = np.random.default_rng(seed)
    A = rng.uniform(0, spread, (N, 2))
    A[rng.integers(0, N)] = A[0]  # two sheep may coincide: repelled by nothing
    r_a = 2.0
    work = sheep_scratch(N)
    work.terms[0, :N], work.terms[1, :N] = A[:, 0], A[:, 1]  # the rows T_X, T_Y
    for i in range(N):
        close, mask, _ = _distances_from(i, work, r_a * r_a)
        dx, dy = A[i, 0] - A[:, 0], A[i, 1] - A[:, 1]
        q = dx * dx + dy * dy  # not ** 2, which is libm's pow
        others = [j for j in range(N) if j != i and q[j] < r_a * r_a]
        assert close == len(others)
        if N <= 64:
            assert mask % 2**64 == sum(1 << j for j in others)  # bit 63 is the sign
        rx = ry = 0.0
        for j in others:
            d = math.sqrt(q[j])
            if d > 0.0:
                rx += (A[i, 0] - A[j, 0]) / d
                ry += (A[i, 1] - A[j, 1]) / d
        got = _repulsion(A, i, work.D2, r_a * r_a, mask) if close > 0 else (0.0, 0.0)
        assert np.array(got).tobytes() == np.array([rx, ry]).tobytes()


@settings(max_examples=12, deadline=None)
@given(N=st.integers(60, 72), seed=st.integers(0, 2**31), spread=st.sampled_from([6.0, 20.0]))
def test_a_flock_wider_than_a_mask_steps_as_the_reference(N, seed, spread):
    # past 64 sheep the step tests every sheep instead of walking masks: the same step either side of 64
    rng = np.random.default_rng(seed)
    world = WorldSettings(N=N, n=N // 2, r_s=40.0)
    A, H, noise = _random_state(rng, N, spread)
    S = rng.uniform(0, spread, 2)
    want_A, want_H = reference.sheep_step(A, H, S, world.packed(), noise)
    got_A, got_H = _numba_step(A, H, S, world.packed(), noise, _nearest_sets(A, N // 2))
    np.testing.assert_allclose(got_A, want_A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got_H, want_H, rtol=0, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(r=st.sampled_from([0.0, 1.0, 3.0, 65.0, 1e-300, np.inf]), data=st.data())
def test_the_reach_in_lanes_is_the_exact_test(r, data):
    # every sheep at once, without a branch: the root's verdict sqrt(q) <= r, also for sheep a rounding away
    # from r (the band where q alone cannot tell) and for lost sheep (NaN, infinity)
    from sim.world import T_REACH, T_X, T_Y, _reach, terms_width

    N = data.draw(st.integers(1, 20))
    S = np.array(data.draw(st.tuples(st.floats(-100, 100), st.floats(-100, 100))))
    angles = data.draw(st.lists(st.floats(0, 2 * np.pi), min_size=N, max_size=N))
    scale = data.draw(st.lists(st.sampled_from([1.0, 1 - 1e-16, 1 + 1e-16, 1 - 1e-15, 1 + 2e-15, 0.5, 2.0]),
                               min_size=N, max_size=N))
    A = S + np.array([[np.cos(a), np.sin(a)] for a in angles]) * (np.nan_to_num(r, posinf=1e300) * np.array(scale))[:, None]
    lost = data.draw(st.none() | st.integers(0, N - 1))
    if lost is not None:
        A[lost] = data.draw(st.sampled_from([(np.nan, 0.0), (np.inf, 0.0), (-np.inf, np.inf)]))
    terms = np.full((TERMS, terms_width(N)), np.nan)
    terms[T_X, :N], terms[T_Y, :N] = A[:, 0], A[:, 1]
    _reach(terms, S[0], S[1], r, r * r * (1.0 - 1e-15), r * r * (1.0 + 1e-15))
    with np.errstate(invalid="ignore"):
        dx, dy = A[:, 0] - S[0], A[:, 1] - S[1]
    with np.errstate(over="ignore", invalid="ignore"):
        want = [math.sqrt(a * a + b * b) <= r for a, b in zip(dx, dy)]
    assert list(terms[T_REACH, :N] == 1.0) == want
    assert set(terms[T_REACH, :N]) <= {0.0, 1.0}


@settings(max_examples=100, deadline=None)
@given(N=st.integers(1, 64), seed=st.integers(0, 2**31), spread=st.sampled_from([3.0, 30.0, 1e149]),
       lost=st.sampled_from([None, np.nan, np.inf, 1e151]))
def test_a_bounded_flocks_rows_are_the_counted_rows(N, seed, spread, lost):
    # a flock within BOUNDED has every row clean, and its rows and masks are _distances_from's without counting
    from sim.world import _bounded, _distance_row, _distances_from, sheep_scratch

    rng = np.random.default_rng(seed)
    A = rng.uniform(-spread, spread, (N, 2))
    if lost is not None:
        A[rng.integers(0, N), rng.integers(0, 2)] = lost
    work, other = sheep_scratch(N), sheep_scratch(N)
    D2 = np.zeros((N, N))  # a row as wide as the flock: not whole chunks of sim.bits.CHUNK unless N is
    narrow = SheepScratch(D2, D2.view(np.int64), other.buf, other.near, other.terms)
    for w in (work, other):
        w.terms[0, :N], w.terms[1, :N] = A[:, 0], A[:, 1]  # the rows T_X, T_Y
    bounded = _bounded(work.terms, N)
    assert bounded == (lost is None)
    for i in range(N):
        close, mask, clean = _distances_from(i, work, 4.0)
        if bounded:
            assert clean and mask == _distance_row(i, other, 4.0) == _distance_row(i, narrow, 4.0)
            assert work.D2[i].tobytes() == other.D2[i].tobytes() and np.isinf(work.D2[i, i])
            assert narrow.D2[i].tobytes() == work.D2[i, :N].tobytes()


def test_the_rows_are_padded_to_the_machines_vectors(monkeypatch):
    # 8 doubles with AVX-512, else 4; compiling for another CPU than this one (NUMBA_CPU_NAME) assumes 4
    from llvmlite import binding

    from sim.lanes import simd_doubles

    monkeypatch.delenv("NUMBA_CPU_NAME", raising=False)
    assert simd_doubles() == (8 if binding.get_host_cpu_features().get("avx512f", False) else 4)
    monkeypatch.setenv("NUMBA_CPU_NAME", "generic")
    assert simd_doubles() == 4


_ANY = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=200, deadline=None)
@given(x=st.lists(_ANY | st.floats(-50, 50), min_size=4, max_size=40), bound=_ANY, data=st.data())
def test_a_distance_chunk_is_the_distance_of_each_column(x, bound, data):
    # NaN, infinities and overflow as well as ordinary positions: the same bits as the scalar expression, +inf
    # past N and at i, and the mask of what is below the bound (NaN compares false)
    from sim.bits import CHUNK

    x = np.array(x)
    y = np.array(data.draw(st.lists(_ANY | st.floats(-50, 50), min_size=x.size, max_size=x.size)))
    start = data.draw(st.integers(0, x.size - CHUNK))
    xi, yi = data.draw(_ANY | st.floats(-50, 50)), data.draw(_ANY | st.floats(-50, 50))
    i, N = data.draw(st.integers(0, x.size - 1)), data.draw(st.integers(0, x.size))
    out = np.full(x.size, 7.0)
    mask = _distance_chunk_in_numba(out, x, y, start, xi, yi, i, N, bound)
    want = np.full(x.size, 7.0)
    with np.errstate(all="ignore"):
        for j in range(start, start + CHUNK):
            dx, dy = np.float64(xi) - x[j], np.float64(yi) - y[j]
            want[j] = dx * dx + dy * dy if (j < N and j != i) else np.inf
    assert out.tobytes() == want.tobytes()
    assert mask == sum(1 << b for b in range(CHUNK) if want[start + b] < bound)


@settings(max_examples=200, deadline=None)
@given(values=st.lists(_ANY | st.integers(0, 3).map(float), min_size=4, max_size=40), data=st.data())
def test_an_inside_chunk_is_the_compare_of_each_value(values, data):
    # on distances and on their bits read as int64 (ties from small integers): the masks of below and equal,
    # and the marks written only in the chunk's columns
    from sim.bits import CHUNK

    row = np.array(values)
    start = data.draw(st.integers(0, row.size - CHUNK))
    threshold = data.draw(st.sampled_from(values) | _ANY)
    for M, t in ((row, np.float64(threshold)), (row.view(np.int64), np.float64(threshold).view(np.int64))):
        marks = np.full(row.size, 5, dtype=np.int64)
        inside, tied = _inside_chunk_in_numba(M, marks, start, t)
        below = [bool(M[start + b] < t) for b in range(CHUNK)]
        assert inside == sum(1 << b for b in range(CHUNK) if below[b])
        assert tied == sum(1 << b for b in range(CHUNK) if M[start + b] == t)
        want = np.full(row.size, 5, dtype=np.int64)
        want[start:start + CHUNK] = below
        assert (marks == want).all()


@given(x=st.integers(-2**63, 2**63 - 1))
def test_popcount_counts_the_set_bits(x):
    assert _popcount_in_numba(np.int64(x)) == bin(x & (2**64 - 1)).count("1")


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_near_extremes_are_the_sorted_ends_of_the_marked_and_the_others(data):
    # rows of ties (small integers), of distinct values and of +inf, with any marks: the count and the three
    # largest marked and three smallest others, copies counted, as sorting each side gives them
    from sim.extremes import LANES, NONE_MARKED, NONE_OTHER

    width = LANES * data.draw(st.integers(0, 8))
    value = st.integers(0, 5).map(float) | st.floats(0, 100) | st.just(np.inf)
    row = np.array(data.draw(st.lists(value, min_size=width, max_size=width)), dtype=np.float64)
    marks = np.array(data.draw(st.lists(st.integers(-2, 2), min_size=width, max_size=width)), dtype=np.int64)
    marked = sorted(row[marks != 0], reverse=True) + [NONE_MARKED] * 3
    others = sorted(row[marks == 0]) + [NONE_OTHER] * 3
    assert _near_extremes_in_numba(row, marks) == (int((marks != 0).sum()), *marked[:3], *others[:3])


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_the_threshold_of_at_most_two_swaps_is_the_nth_smallest(data):
    # any split of a row into n marked and the others: where p3 <= o3 (at most two of the n nearest left out of
    # the marked), _swapped_threshold is the n-th smallest, ties counted
    from sim.world import _swapped_threshold

    value = st.integers(0, 6).map(float) | st.floats(0, 100)
    row = np.array(data.draw(st.lists(value, min_size=2, max_size=30)))
    n = data.draw(st.integers(1, row.size - 1))
    marked = np.zeros(row.size, dtype=bool)
    marked[data.draw(st.permutations(range(row.size)))[:n]] = True
    p = sorted(row[marked], reverse=True) + [-1.0] * 3
    o = sorted(row[~marked]) + [np.inf] * 3
    if p[2] <= o[2]:
        assert _swapped_threshold(*p[:3], *o[:3]) == np.sort(row)[n - 1]
    else:  # three or more swapped: the nearest three unmarked are all nearer than the marked's third largest
        assert (np.sort(row)[:n] != np.sort(row[marked])).any()
