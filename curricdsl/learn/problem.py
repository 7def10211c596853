"""A training problem: what one skill's training needs from a compiled curriculum, as plain kernels and settings.

The evolutionary loop sees only this record, so it can be tested on hand-written problems with known
answers and fed from `curricdsl.compiler.build(...)` in real use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

import numpy as np

from sim.settings import WorldSettings
from sim.starts import EpisodeBatch, SheepStart, ShepherdStart, draw_episodes

# Seeds of training and held-out episodes come from disjoint ranges: run seed s trains on episode seeds
# s * SEED_STRIDE + k and is evaluated on s * SEED_STRIDE + HELD_OUT_OFFSET + k.
SEED_STRIDE = 10_000_000
HELD_OUT_OFFSET = 5_000_000


class TrainSettings(BaseModel):
    """The instructional strategy of one training run (the curriculum's strategy section, flags override)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    population: int = Field(50, ge=4, le=100_000, description="networks per generation")
    generations: int = Field(250, ge=1, le=1_000_000, description="generations of PDE")
    parents: int = Field(8, ge=3, description="survivors kept as parents each generation (the paper's 8)")
    hidden: int = Field(20, ge=1, le=1000, description="most hidden units of a network")
    episodes: int = Field(8, ge=1, le=100_000, description="training episodes each network is scored on")
    resample: bool = Field(
        False, description="draw fresh training starts every generation (default: one fixed set per run, "
        "REFERENCE §4: fresh starts made fitness too noisy to learn)",
    )
    seed: int = Field(0, ge=0, le=2**31, description="seed of the run: networks, PDE and training starts")
    record_every: int = Field(
        0, ge=0, description="keep the best network every this many generations (0: about 5 times a run)"
    )
    until: float | None = Field(
        None, gt=0, le=1, description="completion criterion: end the run early once its best network passes its "
        "assessment on this share of the training episodes (none: train every generation)"
    )
    nonfinite: Literal["error", "worst"] = Field(
        "error", description="a non-finite reward stops the run with an error naming the rule (error) or "
        "scores that network as the worst (worst)",
    )
    duplicate_removal: bool = Field(True, description="diversity guard: drop clones among the survivors")
    rate_restart: bool = Field(True, description="diversity guard: re-draw collapsed crossover/mutation rates")
    repair: Literal["clip", "reflect", "redraw"] = Field(
        "clip", description="how a self-adapted rate that leaves [0, 1] is brought back (the original's is unknown)"
    )

    @model_validator(mode="after")
    def _parents_below_population(self):
        if self.parents >= self.population:
            raise ValueError(f"parents ({self.parents}) must be below population ({self.population})")
        return self

    def recorded_generations(self) -> list[int]:
        """Generations whose best network is kept (the paper's recordings at preset generations)."""
        every = self.record_every or max(1, self.generations // 4)
        gens = set(range(0, self.generations, every)) | {self.generations - 1}
        return sorted(gens)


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
    episodes: int = 20  # held-out episodes of an evaluation
    pass_rate: float = 0.8  # share of held-out episodes that must pass for the run to succeed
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
