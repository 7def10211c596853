"""`CurriculumVectorEnv`: a batch of a skill's episodes stepped together, in one numba call per step."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from curricdsl.gym.batch import Episodes
from curricdsl.gym import checks
from curricdsl.gym.env import SEED_LIMIT, action_space, observation_space
from curricdsl.gym.task import load_task


class CurriculumVectorEnv(VectorEnv):
    """`num_envs` episodes of CurriculumEnv's task (see there for spaces, reward and episode end), stepped in
    parallel over all cores by one kernel call.

    `reset(seed=s)` starts episode seeds s, s + 1, ..., s + num_envs - 1: the batch curricc's own rollouts draw
    from a base seed s. Autoreset is next-step (Gymnasium's default): the step after an episode ends restarts
    it, ignoring its action, with reward 0 and a fresh episode seed drawn from the environment's generator.
    `info` holds arrays over the batch: t, passed, nonfinite, episode_seed, and rules (a dict of arrays by rule).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, curriculum: str | Path, num_envs: int = 8, skill: str | None = None,
                 instruction: str | None = None, assessment: str | None = None, rule_rewards: bool = True):
        self.num_envs = checks.environments(num_envs)
        self.task = load_task(curriculum, skill, instruction, assessment)
        self.single_observation_space = observation_space(self.task)
        self.single_action_space = action_space(self.task)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.rule_names = self.task.rule_names
        self._episodes = Episodes(self.task, self.num_envs, parallel=True, rule_rewards=rule_rewards)
        self._low, self._high = self.task.action_bounds()
        self._actions = np.zeros((self.num_envs, 2))
        self._restart = np.zeros(self.num_envs, dtype=np.bool_)
        self._started = False

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Start every episode: seed s gives episode seeds s, s + 1, ...; a list gives each its own seed (the
        same seed for all scores every policy on the same episode); None draws them from the generator."""
        if seed is None or np.ndim(seed) == 0:
            if seed is not None:
                seed = checks.last_of_seeds(checks.episode_seed(seed), self.num_envs)
            super().reset(seed=seed)
            base = seed if seed is not None else int(self.np_random.integers(0, SEED_LIMIT - self.num_envs))
            seeds = np.arange(base, base + self.num_envs)
        else:
            given = list(np.asarray(seed, dtype=object).reshape(-1))
            if len(given) != self.num_envs:
                raise ValueError(f"reset got {len(given)} seeds for {self.num_envs} environments")
            seeds = np.array([checks.episode_seed(s) for s in given], dtype=np.int64)
            super().reset(seed=int(seeds[0]))
        self._episodes.begin(seeds)
        self._restart[:] = False
        self._started = True
        return self._episodes.obs.copy(), self._info(np.zeros(self.num_envs, dtype=np.bool_))

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        episodes = self._episodes
        self._actions[:] = checks.actions(actions, self.num_envs, self._low, self._high)
        restart = self._restart.copy()
        active = ~restart
        episodes.rewards[restart] = 0.0
        episodes.passed[restart] = False
        if active.any():
            episodes.step(self._actions, active)
        if restart.any():
            seeds = self.np_random.integers(0, SEED_LIMIT, size=int(restart.sum()))
            episodes.begin(seeds, restart)
            episodes.passed[restart] = False  # a restarted episode has not passed anything yet
        rewards = episodes.rewards.copy()
        nonfinite = active & ~np.isfinite(rewards)
        terminated = active & episodes.passed & ~nonfinite
        truncated = active & (((episodes.t >= self.task.steps) & ~terminated) | nonfinite)
        self._restart = terminated | truncated
        return episodes.obs.copy(), rewards, terminated, truncated, self._info(nonfinite, terminated)

    def _info(self, nonfinite: np.ndarray, passed: np.ndarray | None = None) -> dict:
        episodes = self._episodes
        info = {"t": episodes.t.copy(), "passed": episodes.passed.copy() if passed is None else passed,
                "nonfinite": nonfinite, "episode_seed": episodes.seeds.copy()}
        if episodes.rule_rewards:
            info["rules"] = {name: episodes.rules[:, k].copy() for k, name in enumerate(self.rule_names)}
        return info
