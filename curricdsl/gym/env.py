"""`CurriculumEnv`: one skill of a curriculum as a Gymnasium environment, the episode curricc's rollouts run."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
from gymnasium import spaces

from curricdsl.gym import checks
from curricdsl.gym.batch import Episodes
from curricdsl.gym.checks import SEED_LIMIT
from curricdsl.gym.task import Task, load_task


def observation_space(task: Task) -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, shape=(task.n_obs,), dtype=np.float64)


def action_space(task: Task) -> spaces.Box:
    low, high = task.action_bounds()
    return spaces.Box(low, high, dtype=np.float64)


def rule_info(task: Task, values: np.ndarray) -> dict[str, float]:
    """Each rule's contribution to the step's reward, by label (or `rule K` for an unlabelled rule)."""
    return {name: float(values[k]) for k, name in enumerate(task.rule_names)}


class CurriculumEnv(gymnasium.Env):
    """One `train SKILL with INSTRUCTION on ASSESSMENT` line of a curriculum's formative plan.

    ## Description
    The shepherd of the Strömbom world learns SKILL; the curriculum's compiled kernels give the observation,
    the reward and the criterion. `reset(seed=s)` starts the episode that curricc's own rollouts give episode
    seed s, and the same actions make the same episode, bit for bit.

    ## Observation
    Box(-inf, inf, (n_obs,), float64): the entry's `sense` vector, as the generated `observe` kernel writes it.

    ## Action
    Box([heading_low, speed_low], [heading_high, speed_high], float64) from the entry's `act` ranges: the
    heading in radians and the speed as a fraction of delta_s. Actions are clipped into the box; one that is not
    two numbers, or holds NaN, is a ValueError.

    ## Reward
    The instruction's reward of the step (the sum of its rules on the previous and the current frame);
    `info["rules"]` gives each rule's contribution by label.

    ## Start
    The assessment's `start` placements, drawn from the episode seed (sim.starts).

    ## Episode end
    `terminated` when the assessment's `pass when` criterion holds; `truncated` at the assessment's `steps`, or
    when the reward is not finite (`info["nonfinite"]`). `info["passed"]` at reset says the criterion already
    holds at the start (curricc's rollouts score such an episode 0 at step 0).
    """

    metadata = {"render_modes": []}

    def __init__(self, curriculum: str | Path, skill: str | None = None, instruction: str | None = None,
                 assessment: str | None = None, rule_rewards: bool = True):
        self.task = load_task(curriculum, skill, instruction, assessment)
        self.observation_space = observation_space(self.task)
        self.action_space = action_space(self.task)
        self.rule_names = self.task.rule_names
        self._episodes = Episodes(self.task, 1, parallel=False, rule_rewards=rule_rewards)
        self._low, self._high = self.task.action_bounds()
        self._actions = np.zeros((1, 2))
        self._active = np.ones(1, dtype=np.bool_)
        self._over = True

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            seed = checks.episode_seed(seed)
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(0, SEED_LIMIT))
        self._episodes.begin([episode_seed])
        self._over = False
        passed = bool(self._episodes.passed[0])
        return self._episodes.obs[0].copy(), {"episode_seed": episode_seed, "t": 0, "passed": passed}

    def step(self, action):
        if self._over:
            raise RuntimeError("the episode has ended: call reset() before stepping again")
        self._actions[:] = checks.actions(action, 1, self._low, self._high)
        episodes = self._episodes
        episodes.step(self._actions, self._active)
        reward = float(episodes.rewards[0])
        nonfinite = not np.isfinite(reward)
        terminated = bool(episodes.passed[0]) and not nonfinite
        t = int(episodes.t[0])
        truncated = (t >= self.task.steps and not terminated) or nonfinite
        self._over = terminated or truncated
        info = {"t": t, "passed": terminated, "nonfinite": nonfinite}
        if episodes.rule_rewards:
            info["rules"] = rule_info(self.task, episodes.rules[0])
        return episodes.obs[0].copy(), reward, terminated, truncated, info

    @property
    def frame(self) -> np.ndarray:
        """The current feature frame (sim.vocabulary's layout): every named quantity of the world now."""
        return self._episodes.frame(0)

    @property
    def positions(self) -> tuple[np.ndarray, np.ndarray]:
        """(sheep (N, 2), shepherd (2,)) now."""
        return self._episodes.positions(0)
