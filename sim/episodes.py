"""Run a named hand-written controller over seeded episodes and summarise success and completion time."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.controllers import expert_params, observe_frame, random_params, random_policy, strombom_policy
from sim.criteria import goal_reached, zero_reward
from sim.rollout import RolloutResult, rollout
from sim.settings import WorldSettings
from sim.starts import SheepStart, ShepherdStart, default_starts, draw_episodes

CONTROLLERS = ("strombom", "random")


@dataclass(frozen=True)
class Summary:
    """Success and completion steps of a controller over a set of episodes."""

    controller: str
    episodes: int
    successes: int
    success_rate: float
    mean_steps: float | None  # over the successful episodes; None when none succeeded
    median_steps: float | None
    steps_limit: int

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def controller_kernels(name: str, world: WorldSettings, seed: int):
    """(observe, policy, params) of a named hand-written controller."""
    if name == "strombom":
        return observe_frame, strombom_policy, expert_params(world)
    if name == "random":
        return observe_frame, random_policy, random_params(seed)
    raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(CONTROLLERS)}")


def run_controller(
    name: str,
    world: WorldSettings,
    episodes: int,
    seed: int,
    steps: int,
    sheep: SheepStart | None = None,
    shepherd: ShepherdStart | None = None,
) -> tuple[Summary, RolloutResult]:
    """Run `episodes` episodes (seeds seed, seed+1, ...) of a controller until the goal is reached."""
    default_sheep, default_shepherd = default_starts(world)
    batch = draw_episodes(world, sheep or default_sheep, shepherd or default_shepherd,
                          np.arange(seed, seed + episodes), steps)
    observe, policy, params = controller_kernels(name, world, seed)
    result = rollout(world, batch, observe, policy, params, zero_reward, goal_reached)
    return summarise(name, result, steps), result


def summarise(name: str, result: RolloutResult, steps_limit: int) -> Summary:
    passed = result.passed.reshape(-1)
    done = result.steps.reshape(-1)[passed]
    return Summary(
        controller=name,
        episodes=int(passed.size),
        successes=int(passed.sum()),
        success_rate=float(passed.mean()) if passed.size else 0.0,
        mean_steps=float(done.mean()) if done.size else None,
        median_steps=float(np.median(done)) if done.size else None,
        steps_limit=steps_limit,
    )
