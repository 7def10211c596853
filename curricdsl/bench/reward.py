"""`curricc bench reward`: compiled reward and pass kernels against hand-written ones, inside the same rollout.

Two figures per instruction (collect = Algorithm 1, drive = Algorithm 2 of the shipped curriculum):
- ratio: rollout time with the compiled reward + pass test over the time with hand-written numba kernels of
  the same readings (target <= 1.05); least thread CPU time of interleaved repeats, one thread, every step
  run (no stop on pass);
- share: the time of one reward + pass call (through the same first-class function types the rollout uses,
  on the frames of a recorded episode) over the time of one rollout step, at N = 40 (target <= 10%).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from numba import njit, types

from curricdsl.commands.counts import count, max_sheep
from sim.kernel_types import PASSES_SIG, REWARD_SIG, PassesFn, RewardFn
from sim.vocabulary import (S_COLLECT, S_DRIVE, S_FN, S_FORCE, S_FURTHEST, S_FURTHEST_DIST, S_GCM, S_GOAL,
                            S_GOAL_RADIUS, S_HEADING, S_RA, S_RS, S_SHEPHERD, S_T, S_TMAX)

DESCRIPTION = ("compiled reward + pass kernels vs hand-written numba inside the same rollout (ratio), and the "
               "share of a rollout step spent in reward + pass code at N = 40")
SHIPPED = Path(__file__).resolve().parents[2] / "curricula" / "shepherding.curric"


def add_arguments(parser) -> None:
    parser.add_argument("--curriculum", default=str(SHIPPED), help="the curriculum (default: the shipped one)")
    parser.add_argument("--sheep", "-N", type=count(1, max_sheep), default=40, help="flock size N (default 40)")
    parser.add_argument("--steps", type=count(), default=1000, help="steps per episode (default 1000)")
    parser.add_argument("--episodes", type=count(), default=8, help="episodes per timed rollout (default 8)")
    parser.add_argument("--repeat", type=count(), default=5, help="timed repeats; the best is kept (default 5)")


# ---------------------------------------------------------------- hand-written kernels (the shipped readings)

_DTHETA, _DELTA_RA, _DISRUPT, _FORCE_AWARD, _AWAY, _AWAY_FLOCK, _BONUS = math.pi / 8, 3.0, 0.1, 0.5, 1.0, 2.0, 20.0


@njit(cache=True)
def _dist(f, i, g, j):
    dx, dy = f[i] - g[j], f[i + 1] - g[j + 1]
    return math.sqrt(dx * dx + dy * dy)


@njit(cache=True)
def _off(a, b):
    d = abs(a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


@njit(cache=True)
def _towards(f, i, j):
    return math.atan2(f[j + 1] - f[i + 1], f[j] - f[i]) % (2 * math.pi)


@njit(cache=True)
def _common(prev, cur, target, pushed, towards):
    """The heading, approach, disruption, arrival and push terms shared by Algorithms 1 and 2."""
    r = 0.0
    aim = _off(cur[S_HEADING], _towards(prev, S_SHEPHERD, target))
    r += _DTHETA - aim if aim <= _DTHETA else -aim
    near = _dist(cur, S_SHEPHERD, cur, target)
    gain = _dist(prev, S_SHEPHERD, cur, target) - near
    r += gain if gain > 0 else -_AWAY * -gain
    delta = _DELTA_RA * cur[S_RA]
    if near > delta and cur[S_FORCE] > 0.5:
        r -= _DISRUPT
    if near <= delta:
        r += delta - near
    push = _off(_towards(cur, S_SHEPHERD, pushed), _towards(cur, pushed, towards))
    r += _DTHETA - push if push <= _DTHETA else -push
    return r


@njit(REWARD_SIG, cache=True)
def hand_collect(prev, cur):
    """Algorithm 1 as curricula/shepherding.curric reads it."""
    if cur[S_T] <= 0:
        prev = cur
    r = 0.0
    if cur[S_FURTHEST_DIST] <= cur[S_FN] and prev[S_FURTHEST_DIST] > cur[S_FN]:
        r += _BONUS * (cur[S_TMAX] - cur[S_T])
    r += _common(prev, cur, S_COLLECT, S_FURTHEST, S_GCM)
    closer = prev[S_FURTHEST_DIST] - cur[S_FURTHEST_DIST]
    r += 2 * closer if closer > 0 else -_AWAY_FLOCK * -closer
    if _dist(cur, S_SHEPHERD, cur, S_FURTHEST) <= cur[S_RS]:
        r += _FORCE_AWARD
    return r


@njit(REWARD_SIG, cache=True)
def hand_drive(prev, cur):
    """Algorithm 2 as curricula/shepherding.curric reads it."""
    if cur[S_T] <= 0:
        prev = cur
    r = 0.0
    now, before = _dist(cur, S_GCM, cur, S_GOAL), _dist(prev, S_GCM, prev, S_GOAL)
    if now <= cur[S_GOAL_RADIUS] and before > cur[S_GOAL_RADIUS]:
        r += _BONUS * (cur[S_TMAX] - cur[S_T])
    r += _common(prev, cur, S_DRIVE, S_GCM, S_GOAL)
    closer = before - now
    r += 2 * closer if closer > 0 else -_AWAY_FLOCK * -closer
    if _dist(cur, S_SHEPHERD, cur, S_GCM) <= cur[S_RS]:
        r += _FORCE_AWARD
    return r


@njit(PASSES_SIG, cache=True)
def hand_collected(frame):
    return frame[S_FURTHEST_DIST] <= frame[S_FN]


@njit(PASSES_SIG, cache=True)
def hand_delivered(frame):
    dx, dy = frame[S_GCM] - frame[S_GOAL], frame[S_GCM + 1] - frame[S_GOAL + 1]
    return math.sqrt(dx * dx + dy * dy) <= frame[S_GOAL_RADIUS]


@njit(types.float64(RewardFn, PassesFn, types.float64[:, ::1], types.int64), cache=True)
def _score_frames(reward, passes, frames, reps):
    """reps passes over a recorded episode: reward(frame t-1, frame t) and passes(frame t) for every t."""
    total = 0.0
    for _ in range(reps):
        for t in range(1, frames.shape[0]):
            total += reward(frames[t - 1], frames[t])
            if passes(frames[t]):
                total += 1e-9
    return total


# ---------------------------------------------------------------- measuring


def _best(fn, repeat: int) -> float:
    """Least CPU time of this thread over `repeat` calls: everything here runs on the calling thread, and
    thread time leaves out the time other processes hold the core (the machine is shared)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.thread_time()
        fn()
        best = min(best, time.thread_time() - t0)
    return best


def _measure(compiled, instruction, assessment, hand_reward, hand_passes, args) -> dict:
    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.rollout import rollout
    from sim.settings import WorldSettings
    from sim.starts import draw_episodes

    world = WorldSettings(N=args.sheep, n=args.sheep // 2)
    spec = compiled.assessment(assessment)
    batch = draw_episodes(world, spec.sheep, spec.shepherd, np.arange(args.episodes), args.steps)
    params = expert_params(world)
    reward, passes = compiled.reward(instruction), compiled.passes(assessment)

    def run(r, p, record=False):
        return rollout(world, batch, observe_frame, strombom_policy, params, r, p, stop_on_pass=False,
                       parallel=False, record=record)

    run(reward, passes), run(hand_reward, hand_passes)  # load or compile outside the timing
    t_compiled = t_hand = math.inf
    for k in range(args.repeat):  # interleaved in alternating order, so drifting load hits both alike
        for which in ((0, 1) if k % 2 == 0 else (1, 0)):
            if which == 0:
                t_compiled = min(t_compiled, _best(lambda: run(reward, passes), 1))
            else:
                t_hand = min(t_hand, _best(lambda: run(hand_reward, hand_passes), 1))
    frames = np.ascontiguousarray(run(reward, passes, record=True).frames[0])
    reps = max(1, 200_000 // frames.shape[0])
    _score_frames(reward, passes, frames, 1)
    _score_frames(hand_reward, hand_passes, frames, 1)
    calls = reps * (frames.shape[0] - 1)
    per_call = _best(lambda: _score_frames(reward, passes, frames, reps), args.repeat) / calls
    per_call_hand = _best(lambda: _score_frames(hand_reward, hand_passes, frames, reps), args.repeat) / calls
    per_step = t_compiled / (args.steps * args.episodes)
    return {
        "instruction": instruction, "assessment": assessment, "N": args.sheep, "steps": args.steps,
        "episodes": args.episodes,
        "rollout_s_compiled": t_compiled, "rollout_s_hand": t_hand, "ratio": t_compiled / t_hand,
        "us_per_step": per_step * 1e6, "reward_pass_ns_compiled": per_call * 1e9,
        "reward_pass_ns_hand": per_call_hand * 1e9, "kernel_ratio": per_call / per_call_hand,
        "share_of_step": per_call / per_step,
    }


def run(args) -> dict:
    from curricdsl.compiler import build

    compiled = build(args.curriculum)
    rows = [_measure(compiled, "collect", "collect_env", hand_collect, hand_collected, args),
            _measure(compiled, "drive", "drive_env", hand_drive, hand_delivered, args)]
    figures = {"rows": rows, "targets": {"ratio": 1.05, "share_of_step": 0.10}}
    if not args.json:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"curricc bench reward (N = {args.sheep}, {args.steps} steps x {args.episodes} "
                            "episodes, one thread, least thread CPU time of repeats)")
        for col in ("instruction", "µs/step", "rollout ratio", "reward+pass ns", "hand ns", "kernel ratio",
                    "share of step"):
            table.add_column(col, justify="right")
        for r in rows:
            table.add_row(r["instruction"], f"{r['us_per_step']:.2f}", f"{r['ratio']:.3f}",
                          f"{r['reward_pass_ns_compiled']:.0f}", f"{r['reward_pass_ns_hand']:.0f}",
                          f"{r['kernel_ratio']:.2f}", f"{100 * r['share_of_step']:.1f}%")
        Console().print(table)
        print("targets: rollout ratio <= 1.05, share of step <= 10%")
    return figures
