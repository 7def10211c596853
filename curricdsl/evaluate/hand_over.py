"""Hand-over starts: an assessment whose episodes start where the composed policy hands over to a skill.

Skill chaining (Konidaris and Barto 2009): a skill's initiation set must cover the termination set of the
skill before it. For run k, the hierarchy's other skills act with run k's networks from the source
assessment's starts, and the first state at which the selector picks the skill becomes a start. Those source
episodes take the seeds of the episodes asked for (training seeds in training, held-out seeds when the run is
evaluated), so the two never meet. An episode that never reaches the hand-over within the source's steps
gives no start: the next seeds are tried, up to TRIES times as many as asked for. A run then trains on the
starts found (run.json's `hand_over` says how many of how many tried); when none is found it fails, naming
the skill that never handed over.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from curricdsl.errors import WorkError
from sim.starts import EpisodeBatch, episodes_from_states

TRIES = 20  # source episodes tried per start asked for, at most


class HandOverStarts:
    """Assessment.starts of a hand-over assessment for run `seed`: seeds -> the episodes starting at hand-overs.

    `calls` records each call: {"asked", "found", "tried", "first_seed", "last_seed"} (the seeds tried).
    """

    def __init__(self, compiled, out: Path, seed: int, target: str, source: str, steps: int):
        from curricdsl.evaluate.plan import hierarchy_rows, rows
        from curricdsl.evaluate.replay import final_network
        from curricdsl.learn.curriculum import assessment_of
        from curricdsl.learn.hierarchy import pack_hierarchy

        self.compiled, self.target, self.source, self.steps = compiled, target, source, steps
        self.seed = seed
        acting = hierarchy_rows(compiled, rows(compiled, summative=False))
        nets = {r.skill: final_network(out, r, seed) for r in acting if r.skill != target}
        if not nets:
            raise WorkError(f"no skill of the hierarchy acts before {target}: there is nothing to hand over")
        stand_in = next(iter(nets.values()))  # the target never acts: its episode stops when it is chosen
        self.params = pack_hierarchy([nets.get(r.skill, stand_in) for r in acting])
        self.assessment = assessment_of(compiled, source)
        self.calls: list[dict] = []

    def __call__(self, seeds: np.ndarray) -> EpisodeBatch:
        seeds = np.asarray(seeds, dtype=np.int64)
        sheep, shepherd, kept, tried, last = [], [], [], 0, int(seeds[-1])
        block = seeds
        while len(kept) < len(seeds) and tried < TRIES * len(seeds):
            for e, (flock, dog) in self._hand_overs(block).items():
                if len(kept) < len(seeds):
                    sheep.append(flock), shepherd.append(dog), kept.append(int(block[e]))
            tried, last = tried + len(block), int(block[-1])
            block = np.arange(block[-1] + 1, block[-1] + 1 + len(seeds), dtype=np.int64)
        self.calls.append({"asked": int(len(seeds)), "found": len(kept), "tried": tried,
                           "first_seed": int(seeds[0]), "last_seed": last})
        if not kept:
            raise WorkError(f"{', '.join(self._others())} never handed over to {self.target} in run {self.seed}: "
                            f"0 of {tried} episodes from {self.source}'s starts reached the hand-over",
                            hint=f"train the skills before {self.target} further, or give {self.target}'s "
                            "assessment starts of its own")
        return episodes_from_states(np.array(sheep), np.array(shepherd), np.array(kept), self.steps)

    def record(self) -> dict:
        """What run.json keeps: the hand-overs found for training (the first call) and for the held-out
        evaluation (the last), each with the range of source seeds tried."""
        return {"training": self.calls[0], "held_out": self.calls[-1]} if self.calls else {}

    def _hand_overs(self, seeds: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Episode index -> (sheep, shepherd) at the first step the selector picks the target."""
        from curricdsl.learn.hierarchy import hierarchy_policy
        from sim.criteria import zero_reward
        from sim.rollout import rollout

        c = self.compiled
        batch = self.assessment.draw(c.world, seeds)
        res = rollout(c.world, batch, c.observe_hierarchy, hierarchy_policy, self.params.reshape(1, -1),
                      zero_reward, c.hands_over(self.target), n_obs=c.n_obs + 1, stop_on_pass=True, record=True)
        return {e: (res.sheep[e, res.steps[0, e]].copy(), res.shepherd[e, res.steps[0, e]].copy())
                for e in range(len(seeds)) if res.passed[0, e]}

    def _others(self) -> list[str]:
        return [s.split(".")[-1] for s in self.compiled.summative.hierarchy_skills if s != self.target]
