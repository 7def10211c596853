"""The settings a curriculum gives its learner and its assessments, each defined once: fields, limits,
defaults and descriptions, read alike by the checker, the compiler, the learner and the report.

- `TrainSettings`: the instructional strategy of one training run, as the learner takes it.
- `Strategy`: the strategy section as a curriculum writes it (docs/language.md §6), derived from
  TrainSettings: its numbers with their limits and defaults, one word for each of its switches (WORDS), and
  how many runs. `Strategy(...).train_settings()` is the learner's record.
- `AssessmentSettings`: an assessment's step limit, held-out episodes and pass rate.
"""

from __future__ import annotations

import math
from copy import copy
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, create_model, field_validator, model_validator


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

    @field_validator("parents")
    @classmethod
    def _parents_below_population(cls, parents: int, info: ValidationInfo) -> int:
        population = info.data.get("population")
        if population is not None and parents >= population:
            raise ValueError(f"parents ({parents}) must be below population ({population})")
        return parents

    def recorded_generations(self) -> list[int]:
        """Generations whose best network is kept (the paper's recordings at preset generations)."""
        every = self.record_every or max(1, self.generations // 4)
        gens = set(range(0, self.generations, every)) | {self.generations - 1}
        return sorted(gens)


# ---------------------------------------------------------------- the strategy section

NUMBERS = ("population", "generations", "parents", "hidden", "episodes", "seed", "until")  # written as numbers
# written as words: setting -> word -> the TrainSettings fields it sets
WORDS: dict[str, dict[str, dict[str, object]]] = {
    "resample": {"fixed": {"resample": False}, "fresh": {"resample": True}},
    "repair": {"clip": {"repair": "clip"}, "reflect": {"repair": "reflect"}, "random": {"repair": "redraw"}},
    "diversity": {"none": {"duplicate_removal": False, "rate_restart": False},
                  "dedupe": {"duplicate_removal": True, "rate_restart": False},
                  "restart": {"duplicate_removal": False, "rate_restart": True},
                  "both": {"duplicate_removal": True, "rate_restart": True}},
    "nonfinite": {"error": {"nonfinite": "error"}, "worst": {"nonfinite": "worst"}},
}
_WORD_MEANINGS = {
    "resample": "fixed: the same training starts every generation; fresh: new ones each generation",
    "repair": "how a self-adapted rate that leaves [0, 1] is brought back",
    "diversity": "guards against a population of clones: dedupe drops clones, restart re-draws collapsed rates",
    "nonfinite": "a non-finite reward stops the run (error) or scores the network worst (worst)",
}
MAX_SEED = TrainSettings.model_fields["seed"].metadata[-1].le  # the last run's seed is seed + runs - 1
MAX_RUNS = 1000  # runs per row: a strategy's `runs`, and `train --runs` and `evaluate --runs`


def last_seed_beyond(seed: int, runs: int) -> str | None:
    """Why the runs' seeds seed, seed + 1, ..., seed + runs - 1 do not all fit the learner's (at most MAX_SEED),
    or None when they do. The one message of the strategy's check and of `train` and `evaluate`, which prefix
    it with where the seed and runs came from."""
    last = seed + runs - 1
    if last <= MAX_SEED:
        return None
    return f"the last run would have seed {last} ({runs} runs from seed {seed}), above {MAX_SEED}"


def _default_word(setting: str) -> str:
    """The word whose fields TrainSettings holds by default."""
    defaults = {name: f.default for name, f in TrainSettings.model_fields.items()}
    return next(word for word, fields in WORDS[setting].items()
                if all(defaults[k] == v for k, v in fields.items()))


class _StrategyRules(BaseModel):
    """What a strategy must hold across its settings; the fields come from TrainSettings (see Strategy)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    @field_validator("seed", check_fields=False)
    @classmethod
    def _every_run_has_a_seed(cls, seed: int, info: ValidationInfo) -> int:
        runs = info.data.get("runs")
        problem = last_seed_beyond(seed, runs) if runs is not None else None
        if problem:
            raise ValueError(problem)
        return seed

    @model_validator(mode="after")
    def _valid_for_training(self):
        self.train_settings()  # parents below population, and whatever else one run needs
        return self

    def train_settings(self, **overrides) -> TrainSettings:
        """The learner's record: the numbers as they are, each word as the fields it stands for, then the
        overrides (a preset's or the command line's)."""
        values = {name: getattr(self, name) for name in NUMBERS}
        for setting, words in WORDS.items():
            values |= words[getattr(self, setting)]
        return TrainSettings(**(values | overrides))


def _strategy_fields() -> dict:
    fields: dict = {"runs": (int, Field(10, ge=1, le=MAX_RUNS, description="independent runs per skill, with seeds "
                                                                     "seed, seed + 1, ..."))}
    for name in NUMBERS:
        field = TrainSettings.model_fields[name]
        fields[name] = (field.annotation, copy(field))
    for setting, words in WORDS.items():
        fields[setting] = (Literal[tuple(words)], Field(_default_word(setting), description=_WORD_MEANINGS[setting]))
    return fields


Strategy = create_model("Strategy", __base__=_StrategyRules, __doc__="The strategy section of a curriculum: "
                        "TrainSettings' numbers, a word for each of its switches, and how many runs.",
                        **_strategy_fields())


# ---------------------------------------------------------------- assessments


class AssessmentSettings(BaseModel):
    """An assessment's numbers: the step limit of an episode, and how a run is judged on held-out episodes."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    steps: int = Field(1000, ge=1, le=1_000_000, description="the step limit T of an episode")
    episodes: int = Field(20, ge=1, le=100_000, description="held-out episodes a trained network is judged on "
                                                            "(REFERENCE §4: 20 held-out starts)")
    pass_rate: float = Field(0.5, gt=0, le=1, description="the share of those episodes it must pass for the "
                                                          "run to succeed")


# ---------------------------------------------------------------- the learner's actions

# The outputs of a spann_r network (curricdsl.learn.network): the heading is atan2 of two outputs, mapped into
# [0, 2 pi); the speed a sigmoid, a fraction of the shepherd's full step delta_s. The entry's `act` line must
# state exactly these ranges: the network's outputs are not rescaled into others.
ACTIONS: dict[str, tuple[float, float, str, str]] = {  # name -> (low, high, as written, meaning)
    "heading": (0.0, 2.0 * math.pi, "[0, 2 * pi]", "the shepherd's heading, radians"),
    "speed": (0.0, 1.0, "[0, 1]", "the shepherd's speed, a fraction of delta_s"),
}


def example(setting: str) -> str:
    """A value of a setting as a curriculum writes it, for a hint: its default, else (`until`, off by default)
    the top of its range."""
    field = Strategy.model_fields[setting]
    if field.default is not None:
        return str(field.default)
    top = next((m.le for m in field.metadata if getattr(m, "le", None) is not None), 1)
    return str(int(top)) if float(top).is_integer() else str(top)
