"""A training problem: what one skill's training needs from a compiled curriculum, as plain kernels and settings.

The evolutionary loop sees only this record, so it can be tested on hand-written problems with known
answers and fed from `curricdsl.compiler.build(...)` in real use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from curricdsl.schema import AssessmentSettings, TrainSettings  # noqa: F401 (TrainSettings: the learner's record)
from sim.settings import WorldSettings
from sim.starts import EpisodeBatch, SheepStart, ShepherdStart, draw_episodes

# Seeds of training and held-out episodes come from disjoint ranges: run seed s trains on episode seeds
# s * SEED_STRIDE + k and is evaluated on s * SEED_STRIDE + HELD_OUT_OFFSET + k.
SEED_STRIDE = 10_000_000
HELD_OUT_OFFSET = 5_000_000


@dataclass(frozen=True)
class Assessment:
    """Where episodes start, how long they last, what passes, and how many must pass.

    sheep, shepherd: the starts, or tuples of them (the layouts, one drawn per episode: sim.starts).
    starts(seeds) -> EpisodeBatch, when given, makes the episodes instead: an assessment whose starts are the
    states where another skill hands over (evaluate/hand_over.py) has no distribution to draw from.
    """

    name: str
    sheep: SheepStart | tuple
    shepherd: ShepherdStart | tuple
    steps: int
    episodes: int = AssessmentSettings.model_fields["episodes"].default  # held-out episodes of an evaluation
    pass_rate: float = AssessmentSettings.model_fields["pass_rate"].default  # share that must pass for success
    starts: Any = None

    def draw(self, world: WorldSettings, seeds) -> EpisodeBatch:
        """The episodes of these seeds."""
        if self.starts is not None:
            return self.starts(np.asarray(seeds, dtype=np.int64))
        return draw_episodes(world, self.sheep, self.shepherd, seeds, self.steps)


@dataclass(frozen=True)
class Problem:
    """One skill to learn: the world, the learner's senses, the instruction's reward, the assessment.

    observe/reward/passes: kernels with the signatures of sim.kernel_types; explain_nonfinite(prev, cur)
    names the rule that produced a non-finite reward (optional).
    """

    skill: str
    instruction: str
    world: WorldSettings
    observe: Any
    n_obs: int
    reward: Any
    passes: Any
    assessment: Assessment
    explain_nonfinite: Any = None
    source_text: str = ""
    source_hash: str = ""
    source_path: str = ""
