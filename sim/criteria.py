"""Hand-written pass tests and rewards (the compiler generates the curriculum's own)."""

from __future__ import annotations

import math

from numba import njit

from sim.kernel_types import PASSES_SIG, REWARD_SIG
from sim.vocabulary import S_FN, S_FURTHEST_DIST, S_GCM, S_GOAL, S_GOAL_RADIUS


@njit(PASSES_SIG, cache=True)
def goal_reached(frame):
    """The flock is at the goal: GCM within goal_radius of the goal and every sheep within f_N of the GCM."""
    dx = frame[S_GCM] - frame[S_GOAL]
    dy = frame[S_GCM + 1] - frame[S_GOAL + 1]
    return math.sqrt(dx * dx + dy * dy) <= frame[S_GOAL_RADIUS] and frame[S_FURTHEST_DIST] <= frame[S_FN]


@njit(PASSES_SIG, cache=True)
def collected(frame):
    """The flock is collected: every sheep within f_N of the GCM."""
    return frame[S_FURTHEST_DIST] <= frame[S_FN]


@njit(PASSES_SIG, cache=True)
def never(frame):
    """Never passes: the episode runs to its step limit."""
    return False


@njit(REWARD_SIG, cache=True)
def zero_reward(prev, cur):
    """No reward: for rollouts that only measure success and steps."""
    return 0.0


@njit(REWARD_SIG, cache=True)
def goal_progress(prev, cur):
    """How much closer the GCM came to the goal this step (a simple hand-written reward for tests)."""
    d0 = math.sqrt((prev[S_GCM] - prev[S_GOAL]) ** 2 + (prev[S_GCM + 1] - prev[S_GOAL + 1]) ** 2)
    d1 = math.sqrt((cur[S_GCM] - cur[S_GOAL]) ** 2 + (cur[S_GCM + 1] - cur[S_GOAL + 1]) ** 2)
    return d0 - d1
