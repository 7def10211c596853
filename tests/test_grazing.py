"""The grazing flock: while no sheep is within r_s of the shepherd, the rollout follows the flock's own
trajectory, worked out once per episode, and every result is the same, bit for bit, as stepping the sheep."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numba import njit

from sim import reference
from sim.controllers import expert_params, observe_frame, random_params, random_policy, strombom_policy
from sim.criteria import goal_progress, goal_reached, never
from sim.rollout import GRAZING_BYTES, rollout, use_grazing
from sim.settings import WorldSettings
from sim.starts import Scattered, ShepherdAt, ShepherdInBox, draw_episodes
from sim.world import write_frame, write_frame_flock

FIELDS = ("fitness", "steps", "passed", "nonfinite", "sheep", "shepherd", "frames")


def _both(world, batch, policy, params, reward=goal_progress, passes=goal_reached, **kw):
    """The same rollout stepping every sheep and following the grazing flock, recorded."""
    out = [rollout(world, batch, observe_frame, policy, params, reward, passes, record=True, grazing=g, **kw)
           for g in (False, True)]
    return out


def _assert_same(a, b):
    for f in FIELDS:  # bit for bit: signed zeros and NaN payloads too
        assert getattr(a, f).tobytes() == getattr(b, f).tobytes(), f


def _first_contact(res, world, k):
    """The first step t whose sheep step had a sheep within r_s (the state at t - 1), or None."""
    T = int(res.steps.flat[k])
    A, S = res.sheep[k, :T], res.shepherd[k, :T]
    d = np.hypot(A[:, :, 0] - S[:, None, 0], A[:, :, 1] - S[:, None, 1]).min(axis=1)
    hit = np.flatnonzero(d <= world.r_s)
    return int(hit[0]) + 1 if hit.size else None


def test_grazing_flock_is_the_reference_flock_with_the_shepherd_out_of_reach():
    world = WorldSettings(N=10, n=6, r_a=6.0, p=0.3)
    batch = draw_episodes(world, Scattered(box=(0, 0, 20, 20)), ShepherdAt(point=(0, 0)), [3, 4], 40)
    A, H, _ = batch.grazing_flock(world)
    assert A.shape == H.shape == (2, 41, 10, 2)
    w = world.packed()
    for e in range(2):
        a, h = batch.sheep0[e].copy(), np.zeros((10, 2))
        np.testing.assert_array_equal(A[e, 0], a)
        np.testing.assert_array_equal(H[e, 0], h)
        for t in range(1, 41):
            a, h = reference.sheep_step(a, h, np.array([1e12, 1e12]), w, batch.sheep_noise[e, t - 1])
            np.testing.assert_allclose(A[e, t], a, atol=1e-9)
            np.testing.assert_allclose(H[e, t], h, atol=1e-9)
    # the flock does move on its own (repulsion and grazing steps), so the comparison has something to see
    assert np.abs(A[:, -1] - A[:, 0]).max() > 1.0


def test_the_expert_walks_in_from_afar_and_every_step_is_the_same():
    """The shepherd starts out of reach, so the first steps follow the grazing flock, then it comes within
    reach and the sheep are stepped: both halves are exercised, and the records agree at every step."""
    world = WorldSettings(N=12, n=8, r_s=30.0)
    batch = draw_episodes(world, Scattered(box=(75, 75, 150, 150)), ShepherdAt(point=(0, 0)), [1, 2, 3], 400)
    plain, grazing = _both(world, batch, strombom_policy, np.repeat(expert_params(world), 2, axis=0))
    _assert_same(plain, grazing)
    contacts = [_first_contact(plain, world, k) for k in range(6)]
    assert all(c is not None and 10 < c < int(plain.steps.flat[k]) for k, c in enumerate(contacts)), contacts


def test_contact_at_the_start_steps_every_sheep():
    world = WorldSettings(N=8, n=4)
    batch = draw_episodes(world, Scattered(box=(0, 0, 10, 10)), ShepherdAt(point=(5, 5)), [7, 8], 60)
    plain, grazing = _both(world, batch, random_policy, random_params(1, 3), passes=never)
    _assert_same(plain, grazing)
    assert _first_contact(plain, world, 0) == 1


worlds = st.builds(
    lambda N, frac, r_s, r_a, p: WorldSettings(N=N, n=int(frac * (N - 1)), r_s=r_s, r_a=r_a, p=p),
    st.integers(2, 12), st.floats(0, 1), st.sampled_from([0.0, 5.0, 20.0, 65.0, 1e6, float("inf")]),
    st.sampled_from([0.0, 2.0, 8.0]), st.sampled_from([0.0, 0.05, 1.0]),
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world=worlds, seed=st.integers(0, 2**31), networks=st.integers(1, 3), near=st.booleans(),
       parallel=st.booleans())
def test_grazing_gives_the_same_bits_as_stepping_every_sheep(world, seed, networks, near, parallel):
    """Random worlds (r_s from 0 to infinite), random walkers starting near or far from the flock."""
    box = (40, 40, 60, 60) if near else (-150, -150, -100, -100)
    batch = draw_episodes(world, Scattered(box=(50, 50, 70, 70)), ShepherdInBox(box=box), [seed, seed + 1], 80)
    plain, grazing = _both(world, batch, random_policy, random_params(seed % 1000, networks), passes=never,
                           stop_on_pass=False, parallel=parallel)
    _assert_same(plain, grazing)


def test_the_unrecorded_rollout_agrees_too():
    world = WorldSettings(N=10, n=5, r_s=25.0)
    batch = draw_episodes(world, Scattered(box=(60, 60, 90, 90)), ShepherdAt(point=(0, 0)), [11, 12], 300)
    a, b = (rollout(world, batch, observe_frame, strombom_policy, np.repeat(expert_params(world), 3, axis=0),
                    goal_progress, goal_reached, grazing=g) for g in (False, True))
    for f in ("fitness", "steps", "passed", "nonfinite"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_the_batch_keeps_one_grazing_flock_per_world():
    world = WorldSettings(N=6, n=3)
    batch = draw_episodes(world, Scattered(box=(0, 0, 10, 10)), ShepherdAt(point=(0, 0)), [1], 30)
    first = batch.grazing_flock(world)
    assert batch.grazing_flock(world) is first
    other = batch.grazing_flock(WorldSettings(N=6, n=3, r_a=5.0))
    assert other is not first and not np.array_equal(other[0], first[0])


@pytest.mark.parametrize("networks, episodes, steps, N, want", [
    (1, 8, 500, 20, False),  # one network: the trajectory would cost what it saves
    (2, 8, 500, 20, True),
    (50, 8, 1000, 20, True),
    (50, 4000, 1000, 20, False),  # too big to keep
])
def test_use_grazing(networks, episodes, steps, N, want):
    assert use_grazing(networks, episodes, steps, N) is want
    assert (episodes * (steps + 1) * N * 32 <= GRAZING_BYTES) or not want


def test_a_sheep_at_exactly_r_s_is_in_reach():
    """The reach test is sheep_step's own, boundary included: a sheep at exactly r_s is moved by the shepherd."""
    from sim.starts import Given

    world = WorldSettings(N=3, n=1, r_s=30.0, r_a=1.0)
    flock = Given(positions=((30.0, 0.0), (80.0, 80.0), (90.0, 80.0)))
    batch = draw_episodes(world, flock, ShepherdAt(point=(0.0, 0.0)), [5], 5)
    plain, grazing = _both(world, batch, random_policy, random_params(2, 2), passes=never)
    _assert_same(plain, grazing)
    assert _first_contact(plain, world, 0) == 1


@njit
def _both_frames(A, S, heading, speed, w, F, one, other):
    """write_frame into one and write_frame_flock into other. Compiled once, at module level: a function jitted
    inside a hypothesis example compiles afresh in every example (the test took 220 s of 60 compiles)."""
    write_frame(A, S, heading, speed, 3, 10, w, one)
    write_frame_flock(A, S, heading, speed, 3, 10, w, other, F)


@settings(max_examples=60, deadline=None)
@given(N=st.integers(1, 25), seed=st.integers(0, 2**31), spread=st.sampled_from([0.0, 3.0, 40.0]),
       heading=st.floats(-10, 10), speed=st.floats(0, 1))
def test_a_frame_from_the_flocks_part_is_the_frame(N, seed, spread, heading, speed):
    # write_frame_flock (the grazing rollout's) with the part flock_features worked out = write_frame
    from sim.vocabulary import FRAME_SIZE
    from sim.world import FLOCK, flock_features

    rng = np.random.default_rng(seed)
    world = WorldSettings(N=N, n=max(0, N // 2), goal_x=float(rng.uniform(-50, 50)))
    A = rng.uniform(0, spread, (1, 1, N, 2)) + rng.uniform(-80, 80, 2)
    F = np.empty((1, 1, FLOCK))
    flock_features(A, world.packed(), F)
    one, other = np.zeros(FRAME_SIZE), np.zeros(FRAME_SIZE)
    _both_frames(A[0, 0], rng.uniform(-100, 100, 2), heading, speed, world.packed(), F[0, 0], one, other)
    assert one.tobytes() == other.tobytes()
