"""What a curriculum sets besides its kernels: strategy settings with defaults, assessment starts, the plan of
the formative and summative evaluations, action ranges."""

from __future__ import annotations

from dataclasses import dataclass

from curricdsl.check.folding import NotStatic, static_value
from curricdsl.check.strategy import hidden_limit as _hidden_limit
from curricdsl.check.strategy import written_settings
from curricdsl.compiler import emit, ir
from curricdsl.compiler.plan import skill_name
from curricdsl.schema import ACTIONS, AssessmentSettings, Strategy
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings
from sim.starts import (Clustered, Given, Scattered, SheepStart, ShepherdAt, ShepherdInBox, ShepherdInDisc,
                        ShepherdStart, default_starts)

# Defaults of the strategy: those of curricdsl.schema.Strategy (TrainSettings' numbers: the paper's settings
# where it gives them, REFERENCE §2 and §4 otherwise), and the learner.
STRATEGY_DEFAULTS: dict[str, float | int | bool | str] = {"learner": "spann_r", **Strategy().model_dump()}
INT_SETTINGS = {name for name, f in Strategy.model_fields.items() if f.annotation is int}
DEFAULT_STEPS, DEFAULT_EPISODES, DEFAULT_PASS_RATE = (AssessmentSettings.model_fields[name].default
                                                      for name in ("steps", "episodes", "pass_rate"))


@dataclass(frozen=True)
class AssessmentSpec:
    name: str
    sheep: SheepStart
    shepherd: ShepherdStart
    steps: int
    episodes: int
    pass_rate: float


@dataclass(frozen=True)
class SummativeSpec:
    assessment: str
    hierarchy_skills: tuple[str, ...]
    concurrent: tuple[str, ...]  # instruction names learnt together (their rewards summed)
    concurrent_assessment: str | None
    baseline: str | None  # the baseline instruction
    baseline_assessment: str | None
    expert: bool
    concurrent_switch: str = ""  # `a when c else b` when the rewards are switched, "" when they are summed


def _static(ctx, expr, what: str) -> float:
    try:
        return float(static_value(ctx, expr))
    except NotStatic:
        raise ir.CompileError(f"{what} has no value before a run", expr.span) from None


def hidden_limit(ctx) -> int | None:
    """The entry's `network hidden <= H`, if given."""
    limit = _hidden_limit(ctx)
    return int(limit) if limit is not None else None


def resolve_strategy(ctx) -> dict:
    """The strategy section over its defaults (curricdsl.schema.Strategy); `hidden` defaults to the entry's
    limit. Numbers are ints where the schema's fields are."""
    s = ctx.curriculum.strategy
    written = written_settings(ctx, s.settings if s is not None else ())
    limit = hidden_limit(ctx)
    if limit is not None:
        written.setdefault("hidden", limit)
    out = {"learner": s.learner if s is not None and s.learner else STRATEGY_DEFAULTS["learner"]}
    return out | Strategy(**written).model_dump()


def formative(ctx) -> list[tuple[str, str, str]]:
    f = ctx.curriculum.formative
    return [(skill_name(ctx, t.skill), t.instruction, t.assessment) for t in (f.trains if f else ())]


def formative_settings(ctx) -> list[dict]:
    f = ctx.curriculum.formative
    return [{k: int(v) if k in INT_SETTINGS else v for k, v in written_settings(ctx, t.settings).items()}
            for t in (f.trains if f else ())]


def summative(ctx, plan: emit.Plan) -> SummativeSpec | None:
    s = ctx.curriculum.summative
    if s is None:
        return None
    return SummativeSpec(
        assessment=s.assessment, hierarchy_skills=plan.hierarchy_skills, concurrent=plan.concurrent,
        concurrent_assessment=s.concurrent.assessment if s.concurrent else None,
        baseline=s.baseline.instruction if s.baseline else None,
        baseline_assessment=s.baseline.assessment if s.baseline else None,
        expert=s.expert is not None,
        concurrent_switch=_switch_text(s.concurrent) if s.concurrent and s.concurrent.conditions else "")


def _switch_text(c: A.Concurrent) -> str:
    from curricdsl.syntax.formatter import concurrent

    return concurrent(c)


def actions(ctx) -> dict[str, tuple[float, float]]:
    out = {name: (low, high) for name, (low, high, _, _) in ACTIONS.items()}
    entry = ctx.curriculum.entry
    for action in entry.actions if entry else ():
        out[action.name] = (_static(ctx, action.low, f"the range of `{action.name}`"),
                            _static(ctx, action.high, f"the range of `{action.name}`"))
    return out


def assessment_spec(ctx, a: A.Assessment) -> AssessmentSpec:
    world = ctx.world or WorldSettings()
    sheep, shepherd = default_starts(world)
    for p in a.start:
        if p.entity == "sheep":
            sheep = _sheep_start(ctx, p)
        elif p.entity == "shepherd":
            shepherd = _shepherd_start(ctx, p)
    steps = int(_static(ctx, a.steps, "`steps`")) if a.steps is not None else DEFAULT_STEPS
    episodes = int(_static(ctx, a.episodes, "`episodes`")) if a.episodes is not None else DEFAULT_EPISODES
    rate = _static(ctx, a.pass_rate, "the pass rate") if a.pass_rate is not None else DEFAULT_PASS_RATE
    return AssessmentSpec(a.name, sheep, shepherd, steps, episodes, rate)


def _numbers(ctx, exprs) -> tuple[float, ...]:
    return tuple(_static(ctx, e, "a start coordinate") for e in exprs)


def _sheep_start(ctx, p: A.Placement) -> SheepStart:
    if p.how == "at":
        return Given(positions=tuple(_numbers(ctx, (q.x, q.y)) for q in p.points))
    region = p.region
    if isinstance(region, A.Disc):
        cx, cy, r = _numbers(ctx, (region.cx, region.cy, region.r))
        return Clustered(centre=(cx, cy), radius=r)
    x0, y0, x1, y1 = _numbers(ctx, (region.x0, region.y0, region.x1, region.y1))
    if p.how == "clustered":  # clustered in a box: the largest disc inside it
        return Clustered(centre=((x0 + x1) / 2, (y0 + y1) / 2), radius=min(x1 - x0, y1 - y0) / 2)
    return Scattered(box=(x0, y0, x1, y1))


def _shepherd_start(ctx, p: A.Placement) -> ShepherdStart:
    if p.how == "at":
        return ShepherdAt(point=_numbers(ctx, (p.points[0].x, p.points[0].y)))
    r = p.region
    if isinstance(r, A.Disc):
        cx, cy, radius = _numbers(ctx, (r.cx, r.cy, r.r))
        return ShepherdInDisc(centre=(cx, cy), radius=radius)
    return ShepherdInBox(box=_numbers(ctx, (r.x0, r.y0, r.x1, r.y1)))


def spec_data(spec: AssessmentSpec) -> dict:
    return {"sheep": spec.sheep.model_dump(), "shepherd": spec.shepherd.model_dump(), "steps": spec.steps,
            "episodes": spec.episodes, "pass_rate": spec.pass_rate}
