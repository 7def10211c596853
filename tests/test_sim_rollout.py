"""Batch rollouts: determinism, independence of episodes, early stopping, recording, the expert's success."""

from __future__ import annotations

import numpy as np
import pytest

from sim import reference
from sim.controllers import expert_params, observe_frame, random_params, random_policy, strombom_policy
from sim.criteria import collected, goal_progress, goal_reached, never, zero_reward
from sim.episodes import run_controller
from sim.rollout import rollout
from sim.settings import WorldSettings
from sim.starts import (Clustered, Given, Scattered, ShepherdAt, ShepherdInBox, ShepherdInDisc, default_starts,
                        draw_episodes)
from sim.vocabulary import FRAME_SIZE

WORLD = WorldSettings(N=12, n=8)


def _batch(seeds, steps=300, world=WORLD):
    sheep, shepherd = default_starts(world)
    return draw_episodes(world, sheep, shepherd, seeds, steps)


def _expert(batch, world=WORLD, **kw):
    return rollout(world, batch, observe_frame, strombom_policy, expert_params(world), goal_progress,
                   goal_reached, **kw)


def test_same_seed_same_episode_bit_for_bit():
    a = _expert(_batch([5, 6, 7]))
    b = _expert(_batch([5, 6, 7]))
    np.testing.assert_array_equal(a.fitness, b.fitness)
    np.testing.assert_array_equal(a.steps, b.steps)


def test_an_episode_depends_on_its_seed_alone_not_its_batch_or_threads():
    alone = _expert(_batch([7]), parallel=False)
    batch = _expert(_batch([3, 9, 7, 11]), parallel=True)
    assert alone.fitness[0, 0] == batch.fitness[0, 2]
    assert alone.steps[0, 0] == batch.steps[0, 2]
    assert batch.fitness[0, 0] != batch.fitness[0, 1]  # and different seeds do differ


def test_episode_matches_a_reference_loop():
    """The whole episode loop against sim.reference steps and the expert's plain-Python policy."""
    world = WorldSettings(N=8, n=5)
    batch = _batch([2], steps=60, world=world)
    got = rollout(world, batch, observe_frame, strombom_policy, expert_params(world), goal_progress, never,
                  record=True, stop_on_pass=False)
    w = world.packed()
    A, S = batch.sheep0[0].copy(), batch.shepherd0[0].copy()
    H = np.zeros_like(A)
    frame = reference.frame(A, S, 0.0, 0.0, 0, 60, w)
    total = 0.0
    for t in range(1, 61):
        action = np.zeros(2)
        strombom_policy.py_func(frame, expert_params(world)[0], action)
        A, H = reference.sheep_step(A, H, S, w, batch.sheep_noise[0, t - 1])
        S = reference.shepherd_step(S, action[0], action[1], batch.shepherd_noise[0, t - 1], w)
        new = reference.frame(A, S, action[0], action[1], t, 60, w)
        total += goal_progress.py_func(frame, new)
        frame = new
        np.testing.assert_allclose(got.sheep[0, t], A, atol=1e-9)
        np.testing.assert_allclose(got.frames[0, t], frame, atol=1e-9)
    assert got.fitness[0, 0] == pytest.approx(total, abs=1e-9)


def test_stops_early_when_the_pass_test_holds():
    batch = _batch([1, 2, 3, 4], steps=2500)
    stopped = _expert(batch, record=True)
    full = rollout(WORLD, batch, observe_frame, strombom_policy, expert_params(WORLD), goal_progress, never,
                   stop_on_pass=False)
    assert stopped.passed.any()
    for e in np.flatnonzero(stopped.passed[0]):
        t = stopped.steps[0, e]
        assert t < 2500
        assert goal_reached.py_func(stopped.frames[e, t])
        assert not goal_reached.py_func(stopped.frames[e, t - 1])
    assert (full.steps == 2500).all()


def test_recorded_trajectories_are_consistent():
    batch = _batch([4], steps=200)
    res = _expert(batch, record=True, stop_on_pass=False)
    shepherd = res.shepherd[0, : res.steps[0, 0] + 1]
    assert (np.hypot(*np.diff(shepherd, axis=0).T) <= WORLD.delta_s + 1e-9).all()
    np.testing.assert_array_equal(res.sheep[0, 0], batch.sheep0[0])
    assert res.frames.shape == (1, 201, FRAME_SIZE)


def test_non_finite_reward_is_reported_with_its_step():
    from numba import njit

    from sim.kernel_types import REWARD_SIG

    @njit(REWARD_SIG)
    def blows_up(prev, cur):
        return np.inf if cur[0] > -1e300 else 0.0

    res = rollout(WORLD, _batch([1]), observe_frame, strombom_policy, expert_params(WORLD), blows_up, never)
    assert res.nonfinite[0, 0] == 1


def test_a_nan_action_stops_the_episode_before_its_step_as_a_non_finite_one():
    from numba import njit

    from sim.kernel_types import POLICY_SIG
    from sim.vocabulary import S_T

    @njit(POLICY_SIG)
    def fails_at_ten(obs, params, action):  # the expert until the frame of t = 10, then NaN
        strombom_policy(obs, params, action)
        if obs[S_T] >= 10.0:
            action[1] = np.nan

    batch = _batch([1, 2])
    res = rollout(WORLD, batch, observe_frame, fails_at_ten, expert_params(WORLD), goal_progress, never,
                  record=True)
    assert (res.nonfinite == 11).all() and (res.steps == 10).all() and not res.passed.any()
    expert = _expert(batch, stop_on_pass=False, record=True)
    assert (expert.nonfinite == -1).all()  # the same episodes to step 10, bit for bit, and no further
    assert np.array_equal(res.sheep[:, :11], expert.sheep[:, :11])
    assert np.array_equal(res.fitness, _summed(expert, 10))


def _summed(res, steps):
    """The fitness of each recorded episode over its first `steps` steps (goal_progress, the frames' rewards)."""
    from sim.criteria import goal_progress as reward

    frames = res.frames
    return np.array([[sum(reward(frames[e, t - 1].copy(), frames[e, t].copy()) for t in range(1, steps + 1))
                      for e in range(frames.shape[0])]])


def test_many_policy_rows_times_many_episodes():
    batch = _batch([1, 2, 3], steps=100)
    params = np.vstack([random_params(0, 4)])
    res = rollout(WORLD, batch, observe_frame, random_policy, params, zero_reward, never, stop_on_pass=False)
    assert res.fitness.shape == (4, 3) and (res.steps == 100).all()


def test_strombom_expert_herds_when_neighbours_exceed_half_the_flock():
    world = WorldSettings(N=20, n=15)
    summary, _ = run_controller("strombom", world, episodes=8, seed=0, steps=2000)
    assert summary.success_rate >= 0.85
    assert 200 < summary.mean_steps < 1500


def test_strombom_expert_fails_with_few_neighbours_and_random_never_succeeds():
    few, _ = run_controller("strombom", WorldSettings(N=40, n=4), episodes=6, seed=0, steps=1500)
    rnd, _ = run_controller("random", WorldSettings(N=20, n=15), episodes=6, seed=0, steps=1500)
    assert few.success_rate <= 0.2
    assert rnd.success_rate == 0.0


def test_slowdown_switch_changes_the_expert():
    base, _ = run_controller("strombom", WorldSettings(N=15, n=10), episodes=4, seed=3, steps=1500)
    slow, _ = run_controller("strombom", WorldSettings(N=15, n=10, expert_slowdown=True), episodes=4, seed=3,
                             steps=1500)
    assert (base.successes, base.mean_steps) != (slow.successes, slow.mean_steps)


def test_starts_fall_where_they_say():
    rng = np.random.default_rng(0)
    box = Scattered(box=(10, 20, 30, 40)).draw(rng, 500)
    assert box[:, 0].min() >= 10 and box[:, 0].max() <= 30 and box[:, 1].min() >= 20 and box[:, 1].max() <= 40
    disc = Clustered(centre=(5, 5), radius=3).draw(rng, 500)
    assert np.hypot(*(disc - 5).T).max() <= 3
    given = Given(positions=((1, 2), (3, 4))).draw(rng, 2)
    np.testing.assert_array_equal(given, [[1, 2], [3, 4]])
    with pytest.raises(ValueError):
        Given(positions=((1, 2),)).draw(rng, 2)
    with pytest.raises(ValueError):
        Scattered(box=(30, 0, 10, 5))
    p = ShepherdInBox(box=(0, 0, 1, 1)).draw(rng)
    assert 0 <= p[0] <= 1 and 0 <= p[1] <= 1
    np.testing.assert_array_equal(ShepherdAt(point=(2, 3)).draw(rng), [2, 3])


def test_a_shepherd_in_a_disc_is_uniform_over_its_area_on_every_side():
    rng = np.random.default_rng(3)
    points = np.array([ShepherdInDisc(centre=(100, 100), radius=30).draw(rng) for _ in range(4000)]) - 100
    r = np.hypot(*points.T)
    assert r.max() <= 30
    assert abs(np.mean(r <= 30 / np.sqrt(2)) - 0.5) < 0.03  # half the area lies within r / sqrt(2)
    quadrant = (points[:, 0] > 0) * 2 + (points[:, 1] > 0)
    assert np.all(np.abs(np.bincount(quadrant, minlength=4) / len(points) - 0.25) < 0.03)
    with pytest.raises(ValueError):
        ShepherdInDisc(centre=(0, 0), radius=-1)


def test_a_collected_start_passes_at_once():
    world = WorldSettings(N=10, n=5)
    batch = draw_episodes(world, Clustered(centre=(80, 80), radius=1.0), ShepherdAt(point=(0, 0)), [0], 50)
    res = rollout(world, batch, observe_frame, strombom_policy, expert_params(world), zero_reward, collected)
    assert res.passed[0, 0] and res.steps[0, 0] == 0


def test_layouts_split_the_episodes_and_one_layout_is_as_before():
    world = WorldSettings(N=5, n=2)
    right = (Scattered(box=(100, 100, 150, 150)), ShepherdAt(point=(0.0, 0.0)))
    left = (Scattered(box=(0, 100, 50, 150)), ShepherdAt(point=(150.0, 0.0)))
    seeds = np.arange(200)
    one = draw_episodes(world, *right, seeds, 5)
    again = draw_episodes(world, (right[0],), (right[1],), seeds, 5)
    np.testing.assert_array_equal(one.sheep0, again.sheep0)  # a single layout draws no layout number
    np.testing.assert_array_equal(one.sheep_noise, again.sheep_noise)
    both = draw_episodes(world, (right[0], left[0]), (right[1], left[1]), seeds, 5)
    on_left = both.sheep0[:, :, 0].max(axis=1) <= 50
    assert 60 < on_left.sum() < 140  # about half each
    np.testing.assert_array_equal(both.shepherd0[on_left], np.tile([150.0, 0.0], (on_left.sum(), 1)))
    np.testing.assert_array_equal(both.shepherd0[~on_left], np.zeros(((~on_left).sum(), 2)))
    with pytest.raises(ValueError):
        draw_episodes(world, (right[0], left[0]), right[1], seeds, 5)


def test_episodes_from_states_start_there_with_their_seeds_own_noise():
    from sim.starts import episodes_from_states

    world = WorldSettings(N=4, n=2)
    drawn = draw_episodes(world, Scattered(box=(0, 0, 10, 10)), ShepherdAt(point=(0.0, 0.0)), [7, 8], 20)
    states = episodes_from_states(drawn.sheep0 + 50, drawn.shepherd0 + 1, [7, 8], 20)
    np.testing.assert_array_equal(states.sheep0, drawn.sheep0 + 50)
    assert not np.array_equal(states.sheep_noise, drawn.sheep_noise)  # not the noise of the episode it continues
    np.testing.assert_array_equal(states.sheep_noise,
                                  episodes_from_states(drawn.sheep0, drawn.shepherd0, [7, 8], 20).sheep_noise)
