"""Rules that remember and shape, and a hierarchy that holds, against hand-written numba kernels and plain
Python references: tests/data/chain.curric compiled.

- `once`: a clause pays at most once per episode, read from the memory slot of the frame before and set in the
  current one; slots numbered over instructions, rules and clauses in order (curricdsl.check.memory). Checked
  on frame sequences where the condition holds at many steps, inside a real rollout, and for the per-rule
  kernel called after the reward on the same frames or on recorded frames.
- `potential(x, gamma)`: gamma * x - prev(x); its sum over an episode telescopes (gamma 1: x(last) - x(first);
  discounted by gamma: gamma^T x(T) - x(0)).
- `hold`: the selector keeps driving while the hold holds if it chose driving at the step before;
  `hands_over_<skill>` stops a rollout where the hierarchy first picks the skill.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from sim.kernel_types import OBSERVE_SIG, POLICY_SIG, REWARD_SIG
from sim.vocabulary import (FRAME_SIZE, MEMORY_SLOTS, S_COLLECT, S_DRIVE, S_FN, S_FORCE, S_FURTHEST_DIST, S_GCM,
                            S_GOAL, S_GOAL_RADIUS, S_MEMORY, S_SHEPHERD, S_T, S_TMAX)

CHAIN = Path(__file__).parent / "data" / "chain.curric"
BONUS = 10.0
# the once clauses of chain.curric in order: collect's done, settle's award, settle's punish; drive's done
DONE_C, SETTLE_AWARD, SETTLE_PUNISH, DONE_D = (S_MEMORY + k for k in range(4))
SELECTED = S_MEMORY + MEMORY_SLOTS - 1


@njit(cache=True)
def _d(f, i, g, j):
    return math.hypot(f[i] - g[j], f[i + 1] - g[j + 1])


@njit(REWARD_SIG, cache=True)
def collect_by_hand(prev, cur):
    """approach + potential(-furthest_dist) + done (once) + settle (once award, once punish)."""
    if cur[S_T] == 0:
        prev = cur
    r = _d(prev, S_SHEPHERD, cur, S_COLLECT) - _d(cur, S_SHEPHERD, cur, S_COLLECT)
    r += -cur[S_FURTHEST_DIST] + prev[S_FURTHEST_DIST]
    if prev[DONE_C] == 0.0 and cur[S_FURTHEST_DIST] <= cur[S_FN]:
        r += BONUS * (cur[S_TMAX] - cur[S_T])
        cur[DONE_C] = 1.0
    if prev[SETTLE_AWARD] == 0.0 and cur[S_FORCE] > 0.5:
        r += 1.0
        cur[SETTLE_AWARD] = 1.0
    elif prev[SETTLE_PUNISH] == 0.0:
        r -= 2.0
        cur[SETTLE_PUNISH] = 1.0
    return r


@njit(REWARD_SIG, cache=True)
def drive_by_hand(prev, cur):
    """approach + potential(-dist(gcm, goal), 0.99) + done (once)."""
    if cur[S_T] == 0:
        prev = cur
    r = _d(prev, S_SHEPHERD, cur, S_DRIVE) - _d(cur, S_SHEPHERD, cur, S_DRIVE)
    r += 0.99 * -_d(cur, S_GCM, cur, S_GOAL) + _d(prev, S_GCM, prev, S_GOAL)
    if prev[DONE_D] == 0.0 and _d(cur, S_GCM, cur, S_GOAL) <= cur[S_GOAL_RADIUS]:
        r += BONUS * (cur[S_TMAX] - cur[S_T])
        cur[DONE_D] = 1.0
    return r


@pytest.fixture(scope="module")
def compiled():
    from curricdsl.compiler import build

    return build(CHAIN)  # the default build dir beside the file: numba's cache stays warm across sessions


def episode_frames(seed: int, steps: int = 60) -> np.ndarray:
    """Frames of a made-up episode: the flock gathering and spreading, the shepherd near and far, so that
    `furthest_dist <= f_N` and `force` each hold at several steps and fail at others."""
    from sim.settings import WorldSettings
    from sim.world import write_frame

    rng = np.random.default_rng(seed)
    world = WorldSettings(N=10, n=9)
    frames = np.zeros((steps + 1, FRAME_SIZE))
    centre = rng.uniform(40, 160, 2)
    for t in range(steps + 1):
        spread = world.f_N * (0.4 + 1.2 * (0.5 + 0.5 * math.sin(t / 4 + seed)))
        sheep = centre + rng.normal(0, spread / 2, (10, 2))
        shepherd = centre + rng.normal(0, 3 if t % 5 == 0 else 40, 2)
        write_frame(sheep, shepherd, rng.uniform(0, 6), 1.0, t, steps, world.packed(), frames[t])
        centre = centre * 0.97  # towards the goal at the origin
    return frames


def carry_and_score(kernel, frames: np.ndarray) -> np.ndarray:
    """What a rollout does: each frame takes the memory of the one before, then the reward is computed."""
    frames = frames.copy()
    out = np.zeros(len(frames) - 1)
    for t in range(1, len(frames)):
        frames[t, S_MEMORY:] = frames[t - 1, S_MEMORY:]
        out[t - 1] = kernel(frames[t - 1], frames[t])
    return out


@pytest.mark.parametrize("name, by_hand", [("collect", collect_by_hand), ("drive", drive_by_hand)])
def test_once_and_potential_agree_with_hand_written_kernels(compiled, name, by_hand):
    for seed in range(6):
        frames = episode_frames(seed)
        got, want = carry_and_score(compiled.reward(name), frames), carry_and_score(by_hand, frames)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_a_once_clause_pays_once_though_its_condition_holds_many_times(compiled):
    rules = compiled.reward_rules("collect")
    labels = [r.label for r in compiled.rules("collect")]
    done, settle = labels.index("done"), labels.index("settle")
    for seed in range(6):
        frames = episode_frames(seed)
        held = frames[1:, S_FURTHEST_DIST] <= frames[1:, S_FN]
        assert held.sum() >= 3 and (~held).sum() >= 3  # the condition comes and goes
        per_rule, frames = np.zeros((len(frames) - 1, len(labels))), frames.copy()
        for t in range(1, len(frames)):
            frames[t, S_MEMORY:] = frames[t - 1, S_MEMORY:]
            rules(frames[t - 1], frames[t], per_rule[t - 1])
        first = int(np.argmax(held))
        assert np.count_nonzero(per_rule[:, done]) == 1 and per_rule[first, done] == BONUS * (60 - first - 1)
        # settle: each branch pays once, so at most +1 and -2 over the whole episode
        assert sorted(per_rule[per_rule[:, settle] != 0, settle]) in ([-2.0, 1.0], [-2.0], [1.0])
        assert frames[-1, DONE_C] == 1.0 and frames[0, DONE_C] == 0.0


def test_the_per_rule_kernel_after_the_reward_reports_what_the_reward_paid(compiled):
    """The gym calls the reward, then the per-rule kernel, on the same pair of frames; reports call it on
    recorded frames (memory as it stood after each step's reward). Both see what the reward paid."""
    reward, rules, n = compiled.reward("collect"), compiled.reward_rules("collect"), len(compiled.rules("collect"))
    frames = episode_frames(3)
    out, recorded = np.zeros(n), frames.copy()
    for t in range(1, len(frames)):
        recorded[t, S_MEMORY:] = recorded[t - 1, S_MEMORY:]
        total = reward(recorded[t - 1], recorded[t])
        rules(recorded[t - 1], recorded[t], out)
        assert math.isclose(out.sum(), total, rel_tol=1e-12, abs_tol=1e-9)
    again = np.zeros(n)
    for t in range(1, len(frames)):  # the recorded frames once more, as a report replays them
        rules(recorded[t - 1], recorded[t].copy(), again)
        rules(recorded[t - 1], recorded[t], out)
        np.testing.assert_array_equal(again, out)


def test_the_interpreter_has_the_same_memory(compiled):
    from curricdsl.compiler import interpret

    ins = compiled.instructions["collect"]
    rules, n = compiled.reward_rules("collect"), len(compiled.rules("collect"))
    frames, mirror, out = episode_frames(5), None, np.zeros(n)
    mirror = frames.copy()
    for t in range(1, len(frames)):
        frames[t, S_MEMORY:] = frames[t - 1, S_MEMORY:]
        mirror[t, S_MEMORY:] = mirror[t - 1, S_MEMORY:]
        rules(frames[t - 1], frames[t], out)
        np.testing.assert_allclose(out, interpret.rule_values(ins, mirror[t - 1], mirror[t]), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(frames[:, S_MEMORY:], mirror[:, S_MEMORY:])


def test_potential_telescopes_over_an_episode(compiled):
    """Summed over an episode, potential(x) is x(last) - x(first); discounted by gamma, potential(x, gamma)
    sums to gamma^T x(T) - x(0) (Ng, Harada and Russell 1999)."""
    frames = episode_frames(1, steps=200)
    for name, label, gamma, phi in (("collect", "regroup", 1.0, -frames[:, S_FURTHEST_DIST]),
                                    ("drive", "deliver", 0.99, -np.hypot(*(frames[:, S_GCM:S_GCM + 2]
                                                                           - frames[:, S_GOAL:S_GOAL + 2]).T))):
        rules, labels = compiled.reward_rules(name), [r.label for r in compiled.rules(name)]
        out, k, paid = np.zeros(len(labels)), labels.index(label), []
        for t in range(1, len(frames)):
            rules(frames[t - 1], frames[t].copy(), out)
            paid.append(out[k])
        T = len(paid)
        discounted = sum(gamma ** t * f for t, f in enumerate(paid))
        assert math.isclose(discounted, gamma ** T * phi[-1] - phi[0], rel_tol=1e-9, abs_tol=1e-9)
        if gamma == 1.0:
            assert math.isclose(sum(paid), phi[-1] - phi[0], rel_tol=1e-9, abs_tol=1e-9)


def test_inside_a_rollout(compiled):
    """The rollout carries the memory: compiled and hand-written rewards give the same fitness."""
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    spec = compiled.assessment("collect_env")
    batch = draw_episodes(compiled.world, tuple(s for s, _ in spec.layouts), tuple(h for _, h in spec.layouts),
                          [3, 4, 5], 300)
    passes = compiled.passes("shepherd_env")
    for name, by_hand in (("collect", collect_by_hand), ("drive", drive_by_hand)):
        got = rollout(compiled.world, batch, observe_frame, strombom_policy, expert_params(compiled.world),
                      compiled.reward(name), passes, n_obs=FRAME_SIZE, parallel=False)
        want = rollout(compiled.world, batch, observe_frame, strombom_policy, expert_params(compiled.world), by_hand,
                       passes, n_obs=FRAME_SIZE, parallel=False)
        np.testing.assert_allclose(got.fitness, want.fitness, rtol=1e-12)
        np.testing.assert_array_equal(got.steps, want.steps)


# ---------------------------------------------------------------- the hierarchy that holds


def select_by_hand(frame, last: int) -> int:
    """hierarchy: collecting when furthest_dist > f_N else driving; hold driving while furthest_dist <= 2 f_N."""
    if last == 1 and frame[S_FURTHEST_DIST] <= 2 * frame[S_FN]:
        return 1
    return 0 if frame[S_FURTHEST_DIST] > frame[S_FN] else 1


def test_the_selector_holds_driving_and_remembers_its_choice(compiled):
    select, observe = compiled.select_hierarchy, compiled.observe_hierarchy
    held_back = 0
    for seed in range(6):
        frames, last = episode_frames(seed), -1
        obs = np.zeros(compiled.n_obs + 2)  # the choice, the inputs, the learner's frame
        for t in range(len(frames)):
            if t:
                frames[t, S_MEMORY:] = frames[t - 1, S_MEMORY:]
            want = select_by_hand(frames[t], last)
            held_back += want != select_by_hand(frames[t], -1)
            assert select(frames[t]) == want
            assert compiled.hands_over("driving")(frames[t]) == (want == 1)
            assert compiled.hands_over("collecting")(frames[t]) == (want == 0)
            observe(frames[t], obs)
            assert obs[0] == want and frames[t, SELECTED] == want + 1
            last = want
    assert held_back > 0  # the hold changed some choices


def _remembering(observe_hierarchy):
    """An observation for the expert (the frame itself) that also lets the hierarchy remember its choice."""
    @njit(OBSERVE_SIG)
    def observe(frame, obs):
        observe_hierarchy(frame, obs)
        for k in range(frame.shape[0]):
            obs[k] = frame[k]
    return observe


@njit(POLICY_SIG, cache=True)
def _expert_by_choice(obs, params, action):
    """Strömbom's expert, but heading for the point of the skill the hierarchy chose (obs is the frame)."""
    target = S_DRIVE if obs[SELECTED] == 2.0 else S_COLLECT
    action[0] = math.atan2(obs[target + 1] - obs[S_SHEPHERD + 1], obs[target] - obs[S_SHEPHERD])
    if action[0] < 0:
        action[0] += 2 * math.pi
    action[1] = 1.0


def test_a_rollout_stops_where_the_hierarchy_first_hands_over(compiled):
    """hands_over_driving as the pass test stops each episode at the first frame where the hierarchy (its
    memory carried by the rollout) picks driving: the step a recorded run of the same episode shows."""
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    spec = compiled.assessment("shepherd_env")
    batch = draw_episodes(compiled.world, spec.sheep, spec.shepherd, [11, 12, 13, 14], 400)
    observe, params = _remembering(compiled.observe_hierarchy), np.zeros((1, 1))
    stopped = rollout(compiled.world, batch, observe, _expert_by_choice, params, compiled.reward("drive"),
                      compiled.hands_over("driving"), n_obs=FRAME_SIZE, parallel=False)
    whole = rollout(compiled.world, batch, observe, _expert_by_choice, params, compiled.reward("drive"),
                    compiled.passes("shepherd_env"), n_obs=FRAME_SIZE, stop_on_pass=False, record=True,
                    parallel=False)
    handed = 0
    for e in range(batch.episodes):
        choices, last = [], -1
        for t in range(int(whole.steps[0, e]) + 1):
            frame = whole.frames[e, t]
            assert frame[SELECTED] == last + 1  # the memory carried: the choice of the frame before
            last = select_by_hand(frame, last)
            choices.append(last)
        if 1 in choices:
            handed += 1
            assert stopped.passed[0, e] and stopped.steps[0, e] == choices.index(1)
        else:
            assert not stopped.passed[0, e]
    assert handed >= 2
