"""Hand-written training problems with known answers, for testing the learner without the compiler."""

from __future__ import annotations

import math

from numba import njit

from curricdsl.learn.problem import Assessment, Problem
from sim.kernel_types import OBSERVE_SIG, PASSES_SIG, REWARD_SIG
from sim.settings import WorldSettings
from sim.starts import Clustered, ShepherdInBox
from sim.vocabulary import S_GOAL, S_L, S_SHEPHERD


@njit(OBSERVE_SIG, cache=True)
def observe_goal(frame, obs):
    """Inputs: the goal relative to the shepherd, divided by the field size, and a bias of 1."""
    obs[0] = (frame[S_GOAL] - frame[S_SHEPHERD]) / frame[S_L]
    obs[1] = (frame[S_GOAL + 1] - frame[S_SHEPHERD + 1]) / frame[S_L]
    obs[2] = 1.0


@njit(REWARD_SIG, cache=True)
def approach_goal(prev, cur):
    """How much closer the shepherd came to the goal this step: at most delta_s, by heading straight there."""
    d0 = math.hypot(prev[S_GOAL] - prev[S_SHEPHERD], prev[S_GOAL + 1] - prev[S_SHEPHERD + 1])
    d1 = math.hypot(cur[S_GOAL] - cur[S_SHEPHERD], cur[S_GOAL + 1] - cur[S_SHEPHERD + 1])
    return d0 - d1


@njit(PASSES_SIG, cache=True)
def shepherd_at_goal(frame):
    return math.hypot(frame[S_GOAL] - frame[S_SHEPHERD], frame[S_GOAL + 1] - frame[S_SHEPHERD + 1]) < 3.0


def reach_goal_problem(steps: int = 200) -> Problem:
    """Walk the shepherd to the goal at the origin: the best policy heads straight for it at full speed.

    Its fitness is then about the start distance less 3 (the pass radius); random networks wander off."""
    world = WorldSettings(N=3, n=1)
    assessment = Assessment(
        name="reach_env",
        sheep=Clustered(centre=(140.0, 140.0), radius=2.0),  # far away: the sheep play no part
        shepherd=ShepherdInBox(box=(20.0, 20.0, 50.0, 50.0)),  # 28-71 from the goal: reachable in 48 steps at full speed
        steps=steps,
        episodes=6,
        pass_rate=0.8,
    )
    return Problem(skill="reach", instruction="approach", world=world, observe=observe_goal, n_obs=3,
                   reward=approach_goal, passes=shepherd_at_goal, assessment=assessment, source_text="# test\n")
