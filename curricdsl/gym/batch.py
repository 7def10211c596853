"""E episodes of one task held in arrays: their starts and noise drawn from seeds, stepped by one kernel call."""

from __future__ import annotations

import numpy as np

from curricdsl.gym import kernels
from curricdsl.gym.task import Task
from sim.starts import draw_episodes
from sim.vocabulary import FRAME_SIZE
from sim.world import TERMS, terms_width


class Episodes:
    """The state of E episodes of `task` (layout in curricdsl.gym.kernels); `parallel` steps them on all cores.

    Each episode is drawn from its own seed by sim.starts.draw_episodes, exactly as curricc's rollouts draw
    theirs, so episode seed s here is episode seed s there.
    """

    def __init__(self, task: Task, count: int, parallel: bool, rule_rewards: bool = True):
        E, N, T = int(count), task.world.N, task.steps
        self.task, self.count, self.rule_rewards = task, E, rule_rewards
        self.w = task.world.packed()
        self.sheep = np.zeros((E, 2, N, 2))
        self.headings = np.zeros((E, 2, N, 2))
        self.shepherd = np.zeros((E, 2, 2))
        self.frames = np.zeros((E, 2, FRAME_SIZE))
        self.parity = np.zeros(E, dtype=np.int64)
        self.t = np.zeros(E, dtype=np.int64)
        self.D2 = np.zeros((E, N, terms_width(N)))
        self.R = np.zeros((E, TERMS, terms_width(N)))  # the terms of the sheep step
        self.buf = np.zeros((E, N))
        self.near = np.zeros((E, N, terms_width(N)), dtype=np.int64)  # sim.world.SheepScratch.near
        self.sheep_eps = np.zeros((E, T, N, 3))
        self.shepherd_eps = np.zeros((E, T, 2))
        self.seeds = np.zeros(E, dtype=np.int64)
        # the inputs and one slot past them: a framed entry's angle, which the step turns the heading by
        self._obs = np.zeros((E, task.n_obs + 1))
        self.obs = self._obs[:, :task.n_obs]  # what the agent sees (a view)
        self.rewards = np.zeros(E)
        self.passed = np.zeros(E, dtype=np.bool_)
        self.rules = np.zeros((E, max(len(task.rule_names), 1)))
        self._step = kernels.step_parallel if parallel else kernels.step_serial
        self._kernels = kernels.first_class((task.observe, task.reward, task.rules, task.passes))

    def begin(self, seeds, which: np.ndarray | None = None) -> None:
        """Start the episodes marked in `which` (all by default) from the given seeds, one per marked episode."""
        which = np.ones(self.count, dtype=np.bool_) if which is None else np.asarray(which, dtype=np.bool_)
        seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
        task, (observe, _, _, passes) = self.task, self._kernels
        drawn = draw_episodes(task.world, task.spec.sheep, task.spec.shepherd, seeds, task.steps)
        sheep0 = np.zeros((self.count, task.world.N, 2))
        shepherd0 = np.zeros((self.count, 2))
        index = np.flatnonzero(which)
        sheep0[index], shepherd0[index] = drawn.sheep0, drawn.shepherd0
        self.sheep_eps[index], self.shepherd_eps[index] = drawn.sheep_eps, drawn.shepherd_eps
        self.seeds[index] = seeds
        self.rules[index] = 0.0
        kernels.begin(observe, passes, self.w, task.steps, sheep0, shepherd0, self.sheep, self.headings,
                      self.shepherd, self.frames, self.parity, self.t, self.near, which, self._obs, self.passed)

    def step(self, actions: np.ndarray, active: np.ndarray) -> None:
        """Every episode marked in `active` takes one step with its row of actions (E, 2)."""
        observe, reward, rules, passes = self._kernels
        self._step(observe, reward, rules, passes, self.w, self.task.steps, self.sheep, self.headings, self.shepherd,
                   self.frames, self.parity, self.t, self.D2, self.R, self.buf, self.near, self.sheep_eps,
                   self.shepherd_eps, actions, active, self.rule_rewards, self._obs, self.rewards, self.passed,
                   self.rules)

    def frame(self, e: int) -> np.ndarray:
        """The current feature frame of episode e (sim.vocabulary layout), a copy."""
        return self.frames[e, self.parity[e]].copy()

    def positions(self, e: int) -> tuple[np.ndarray, np.ndarray]:
        """(sheep (N, 2), shepherd (2,)) of episode e now, copies."""
        return self.sheep[e, self.parity[e]].copy(), self.shepherd[e, self.parity[e]].copy()
