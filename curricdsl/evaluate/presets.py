"""Presets of `curricc evaluate` and `curricc run`: how much of the curriculum's strategy to spend."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class Preset(BaseModel):
    """Overrides of the curriculum's strategy (None keeps the curriculum's value)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field(description="the preset's name")
    runs: int | None = Field(None, ge=1, description="independent runs per trained row")
    generations: int | None = Field(None, ge=1, description="generations per run")
    population: int | None = Field(None, ge=4, description="networks per generation")
    parents: int | None = Field(None, ge=3, description="survivors kept as parents")
    episodes: int | None = Field(None, ge=1, description="training episodes per network")
    held_out: int | None = Field(None, ge=1, description="held-out evaluation episodes per run (default: the assessment's)")

    def train_overrides(self) -> dict:
        return {k: getattr(self, k) for k in ("generations", "population", "parents", "episodes")
                if getattr(self, k) is not None}


PRESETS = {
    # seconds: checks that a curriculum runs end to end (used by the tests)
    "smoke": Preset(name="smoke", runs=1, generations=3, population=8, parents=3, episodes=2, held_out=3),
    # about three and a half minutes on a 2-core machine (3 min 35 s with the report, the shipped curriculum's
    # 19 rows, numba's cache warm): the curriculum's own population and episodes for 40 of the paper's 250
    # generations, 2 runs; enough to see the skills learnt (collecting, driving and the hierarchy pass in both
    # runs of the shipped curriculum) and every table and figure, not to judge the instruction
    "quick": Preset(name="quick", runs=2, generations=40, held_out=10),
    # the paper's strategy as the curriculum states it (population 50, 250 generations, 8 parents, 10 runs)
    "paper": Preset(name="paper"),
}
