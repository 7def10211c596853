"""The shipped curriculum's rewards against hand-written numba kernels of the paper's Algorithms 1-2 and Eq. 1.

The kernels below are written from the paper and the READING comments of curricula/shepherding.curric, not
from the compiler's output: distances by math.hypot, angle differences by wrapping into [-pi, pi), so they
share no helper with the generated code. The compiled kernels must agree with them to 1e-12 on 12,000
random feature-frame pairs, and inside a real rollout.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from sim.kernel_types import REWARD_SIG
from sim.vocabulary import (FRAME_SIZE, S_COLLECT, S_DRIVE, S_FN, S_FORCE, S_FURTHEST, S_FURTHEST_DIST, S_GCM,
                            S_GOAL, S_GOAL_RADIUS, S_HEADING, S_RA, S_RS, S_SHEPHERD, S_SPREAD, S_T, S_TMAX)

ROOT = Path(__file__).resolve().parent.parent
SHEPHERDING = ROOT / "curricula" / "shepherding.curric"
PAIRS = 12_000

# The readings of curricula/shepherding.curric (its consts), restated.
DTHETA = math.pi / 8
DELTA_PER_RA = 3.0
DISRUPT_COST, FORCE_AWARD, AWAY, AWAY_FLOCK, BONUS, TAU = 0.1, 0.5, 1.0, 2.0, 20.0, 0.0


@njit(cache=True)
def _d(f, i, g, j):
    """Distance between the point at slot i of frame f and the point at slot j of frame g."""
    return math.hypot(f[i] - g[j], f[i + 1] - g[j + 1])


@njit(cache=True)
def _heading_to(f, i, g, j):
    """Direction from point i of f to point j of g, radians."""
    return math.atan2(g[j + 1] - f[i + 1], g[j] - f[i])


@njit(cache=True)
def _off(a, b):
    """|a - b| wrapped to [0, pi]."""
    d = (a - b + math.pi) % (2 * math.pi) - math.pi
    return abs(d)


@njit(cache=True)
def _aim_push(prev, cur, target, pushed, towards):
    """Lines 4-10 and 22-28 of Algorithms 1-2: the heading term and the push-direction term."""
    r = 0.0
    aim = _off(cur[S_HEADING], _heading_to(prev, S_SHEPHERD, prev, target))
    r += DTHETA - aim if aim <= DTHETA else -aim
    push = _off(_heading_to(cur, S_SHEPHERD, cur, pushed), _heading_to(cur, pushed, cur, towards))
    r += DTHETA - push if push <= DTHETA else -push
    return r


@njit(cache=True)
def _approach(prev, cur, target):
    """Lines 11-21: progress towards the current target point, the disruption penalty, the arrival award."""
    r = 0.0
    gain = _d(prev, S_SHEPHERD, cur, target) - _d(cur, S_SHEPHERD, cur, target)
    r += gain if gain > 0 else -AWAY * -gain
    delta = DELTA_PER_RA * cur[S_RA]
    near = _d(cur, S_SHEPHERD, cur, target)
    if near > delta and cur[S_FORCE] > 0.5:
        r -= DISRUPT_COST
    if near <= delta:
        r += delta - near
    return r


@njit(REWARD_SIG, cache=True)
def algorithm1(prev, cur):
    """Algorithm 1, the collection reward, as the shipped curriculum reads it."""
    if cur[S_T] == 0:
        prev = cur
    r = 0.0
    if cur[S_FURTHEST_DIST] <= cur[S_FN] and prev[S_FURTHEST_DIST] > cur[S_FN]:
        r += BONUS * (cur[S_TMAX] - cur[S_T])  # C(t): the bonus for the steps left
    r += _aim_push(prev, cur, S_COLLECT, S_FURTHEST, S_GCM)
    r += _approach(prev, cur, S_COLLECT)
    closer = prev[S_FURTHEST_DIST] - cur[S_FURTHEST_DIST]
    r += 2 * closer if closer > 0 else -AWAY_FLOCK * -closer
    if _d(cur, S_SHEPHERD, cur, S_FURTHEST) <= cur[S_RS]:
        r += FORCE_AWARD  # CF(t)
    return r


@njit(REWARD_SIG, cache=True)
def algorithm2(prev, cur):
    """Algorithm 2, the driving reward, as the shipped curriculum reads it."""
    if cur[S_T] == 0:
        prev = cur
    r = 0.0
    if _d(cur, S_GCM, cur, S_GOAL) <= cur[S_GOAL_RADIUS] and _d(prev, S_GCM, prev, S_GOAL) > cur[S_GOAL_RADIUS]:
        r += BONUS * (cur[S_TMAX] - cur[S_T])  # D(t)
    r += _aim_push(prev, cur, S_DRIVE, S_GCM, S_GOAL)
    r += _approach(prev, cur, S_DRIVE)
    closer = _d(prev, S_GCM, prev, S_GOAL) - _d(cur, S_GCM, cur, S_GOAL)
    r += 2 * closer if closer > 0 else -AWAY_FLOCK * -closer
    if _d(cur, S_SHEPHERD, cur, S_GCM) <= cur[S_RS]:
        r += FORCE_AWARD  # DF(t)
    return r


@njit(REWARD_SIG, cache=True)
def equation1(prev, cur):
    """Eq. 1, the baseline: four metrics scored +-1 per step, tau at the first step, the final state at T."""
    if cur[S_T] == 0:
        prev = cur
    r = TAU if cur[S_T] == 1 else 0.0
    r += 1.0 if _d(cur, S_SHEPHERD, cur, S_DRIVE) < _d(prev, S_SHEPHERD, cur, S_DRIVE) else -1.0
    r += 1.0 if _d(cur, S_SHEPHERD, cur, S_GCM) < _d(prev, S_SHEPHERD, cur, S_GCM) else -1.0
    r += 1.0 if cur[S_SPREAD] < prev[S_SPREAD] else -1.0
    r += 1.0 if _d(cur, S_GCM, cur, S_GOAL) < _d(prev, S_GCM, prev, S_GOAL) else -1.0
    if cur[S_T] == cur[S_TMAX]:
        r -= 4 * (_d(cur, S_SHEPHERD, cur, S_GCM) + _d(cur, S_GCM, cur, S_GOAL) + cur[S_FURTHEST_DIST])
    return r


def random_pairs(count: int, seed: int = 7):
    """(prev, cur) frames: positions over and around the field, both sides of every threshold."""
    from sim.settings import WorldSettings
    from sim.world import write_frame

    rng = np.random.default_rng(seed)
    world = WorldSettings(N=20, n=12)
    w = world.packed()
    T = 500
    prevs, curs = np.zeros((count, FRAME_SIZE)), np.zeros((count, FRAME_SIZE))
    for k in range(count):
        t = int(rng.choice([0, 1, T, rng.integers(2, T)], p=[0.02, 0.08, 0.1, 0.8]))
        spread = rng.choice([2.0, 8.0, 40.0])
        centre = rng.uniform(-20, 170, 2)
        A0 = centre + rng.normal(0, spread, (20, 2))
        A1 = A0 + rng.normal(0, rng.choice([0.3, 3.0]), (20, 2))
        S0 = centre + rng.normal(0, rng.choice([5.0, 30.0, 80.0]), 2)
        S1 = S0 + rng.normal(0, 1.5, 2)
        if rng.uniform() < 0.1:  # the flock at the goal
            A0 -= A0.mean(axis=0) - rng.normal(0, 8, 2)
            A1 -= A1.mean(axis=0) - rng.normal(0, 8, 2)
        write_frame(A0, S0, rng.uniform(0, 7), 1.0, max(t - 1, 0), T, w, prevs[k])
        write_frame(A1, S1, rng.uniform(0, 7), rng.uniform(), t, T, w, curs[k])
        if rng.uniform() < 0.2:  # aim almost exactly at the target point
            tx, ty = prevs[k, S_COLLECT] - prevs[k, S_SHEPHERD], prevs[k, S_COLLECT + 1] - prevs[k, S_SHEPHERD + 1]
            curs[k, S_HEADING] = (math.atan2(ty, tx) + rng.normal(0, 0.3)) % (2 * math.pi)
    return prevs, curs


@pytest.fixture(scope="module")
def compiled():
    from curricdsl.compiler import build

    return build(SHEPHERDING)  # the default build dir beside the curriculum: warm across sessions


@pytest.fixture(scope="module")
def pairs():
    return random_pairs(PAIRS)


def _values(kernel, prevs, curs) -> np.ndarray:
    return np.array([kernel(p, c) for p, c in zip(prevs, curs)])


@pytest.mark.parametrize("instruction, hand", [("collect", algorithm1), ("drive", algorithm2), ("eq1", equation1)])
def test_compiled_reward_agrees_with_hand_written(compiled, pairs, instruction, hand):
    prevs, curs = pairs
    want, got = _values(hand, prevs, curs), _values(compiled.reward(instruction), prevs, curs)
    assert np.isfinite(want).all()
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    # the frames exercise the branches: both signs and a spread of values
    assert (want > 0).mean() > 0.05 and (want < 0).mean() > 0.05
    assert len(np.unique(np.round(want, 6))) > PAIRS // 10


def test_per_rule_kernel_sums_to_the_reward(compiled, pairs):
    prevs, curs = pairs
    rules = compiled.reward_rules("collect")
    n = len(compiled.rules("collect"))
    assert n == 8
    out = np.zeros(n)
    for p, c in zip(prevs[:500], curs[:500]):
        rules(p, c, out)
        assert math.isclose(out.sum(), algorithm1(p, c), rel_tol=1e-12, abs_tol=1e-12)


def _with_concurrent(line: str, tmp_path, monkeypatch):
    """The shipped curriculum with another concurrent line (it ships the revision on bonuses paid once)."""
    from curricdsl.compiler import build

    monkeypatch.setenv("CURRICC_BUILD_DIR", str(tmp_path / "build"))
    text = SHEPHERDING.read_text().replace("    concurrent collect_once + drive_once\n", f"    concurrent {line}\n")
    assert f"concurrent {line}\n" in text
    path = tmp_path / "variant.curric"
    path.write_text(text)
    return build(path)


def test_concurrent_reward_is_the_sum(pairs, tmp_path, monkeypatch):
    """The paper's reading, `concurrent collect + drive`, against the hand-written Algorithms 1 and 2."""
    summed = _with_concurrent("collect + drive", tmp_path, monkeypatch)
    prevs, curs = pairs
    got = _values(summed.concurrent_reward, prevs[:2000], curs[:2000])
    want = _values(algorithm1, prevs[:2000], curs[:2000]) + _values(algorithm2, prevs[:2000], curs[:2000])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_switched_concurrent_reward_is_the_first_whose_condition_holds(pairs, tmp_path, monkeypatch):
    """`concurrent collect when furthest_dist > f_N else drive` against the hand-written Algorithms 1 and 2."""
    switched = _with_concurrent("collect when furthest_dist > f_N else drive", tmp_path, monkeypatch)
    assert switched.summative.concurrent_switch == "collect when furthest_dist > f_N else drive"
    prevs, curs = pairs[0][:2000], pairs[1][:2000]
    scattered = curs[:, S_FURTHEST_DIST] > curs[:, S_FN]
    assert 0.1 < scattered.mean() < 0.9  # both branches are taken
    want = np.where(scattered, _values(algorithm1, prevs, curs), _values(algorithm2, prevs, curs))
    np.testing.assert_allclose(_values(switched.concurrent_reward, prevs, curs), want, rtol=1e-12, atol=1e-12)


def test_revision_changes_only_its_rules(compiled, pairs):
    prevs, curs = pairs
    base = _values(compiled.reward("collect"), prevs[:2000], curs[:2000])
    literal = _values(compiled.reward("collect_literal"), prevs[:2000], curs[:2000])
    assert not np.allclose(base, literal)
    assert [r.label for r in compiled.rules("drive_quiet")] == [r.label for r in compiled.rules("drive")
                                                                 if r.label != "disrupt"]


def test_inside_a_rollout(compiled):
    """The compiled and the hand-written reward give the same fitness in the simulator's own loop."""
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    spec = compiled.assessment("collect_env")
    batch = draw_episodes(compiled.world, spec.sheep, spec.shepherd, [3, 4], 200)
    params = expert_params(compiled.world)
    passes = compiled.passes("collect_env")
    got = rollout(compiled.world, batch, observe_frame, strombom_policy, params, compiled.reward("collect"), passes,
                  n_obs=FRAME_SIZE, parallel=False)
    want = rollout(compiled.world, batch, observe_frame, strombom_policy, params, algorithm1, passes,
                   n_obs=FRAME_SIZE, parallel=False)
    np.testing.assert_allclose(got.fitness, want.fitness, rtol=1e-12)
    np.testing.assert_array_equal(got.steps, want.steps)
    assert (got.nonfinite == -1).all()
