"""What a curriculum sets besides its kernels: strategy settings with defaults, assessment starts, the plan of
the formative and summative evaluations, action ranges."""

from __future__ import annotations

import math
from dataclasses import dataclass

from curricdsl.check.values import NotStatic, static_value
from curricdsl.compiler import emit, ir
from curricdsl.compiler.plan import skill_name
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings
from sim.starts import (Clustered, Given, Scattered, SheepStart, ShepherdAt, ShepherdInBox, ShepherdInDisc,
                        ShepherdStart, default_starts)

# Defaults of the strategy (the paper's settings where it gives them, REFERENCE §2 and §4 otherwise).
STRATEGY_DEFAULTS: dict[str, float | int | bool | str] = {
    "learner": "spann_r",
    "population": 50,  # paper
    "generations": 250,  # paper
    "parents": 8,  # paper: "8 selected parents", read as the survivor cap
    "runs": 10,  # paper: 10 independent runs per behaviour
    "hidden": 20,  # paper: at most 20 hidden units (the entry's `network hidden <= H` if given)
    "episodes": 8,  # training episodes per network and generation (REFERENCE §4)
    "seed": 0,
    "resample": "fixed",  # the same training starts every generation (REFERENCE §4: fresh ones collapse PDE)
    "repair": "clip",
    "diversity": "both",
    "nonfinite": "error",  # a non-finite reward stops the evaluation; `worst` scores the network as worst
}
INT_SETTINGS = {"population", "generations", "parents", "runs", "hidden", "episodes", "seed"}
DEFAULT_EPISODES = 20  # evaluation episodes of an assessment that names none (REFERENCE §4: 20 held-out starts)
DEFAULT_PASS_RATE = 0.5  # fraction of an assessment's episodes to pass, when the curriculum names none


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


def _setting_value(ctx, s: A.Setting):
    if isinstance(s.value, A.Name) and s.value.id not in ctx.consts and s.value.id != "pi" \
            and s.value.id not in ctx.static and s.value.id not in WorldSettings.model_fields:
        word = s.value.id
        return {"true": True, "false": False}.get(word, word)
    value = _static(ctx, s.value, f"the setting `{s.name}`")
    return int(value) if s.name in INT_SETTINGS and value == int(value) else value


def hidden_limit(ctx) -> int | None:
    entry = ctx.curriculum.entry
    for limit in entry.limits if entry else ():
        if limit.name == "hidden":
            return int(_static(ctx, limit.value, "the network limit `hidden`"))
    return None


def resolve_strategy(ctx) -> dict:
    """The strategy's settings over STRATEGY_DEFAULTS; `hidden` defaults to the entry's limit."""
    out = dict(STRATEGY_DEFAULTS)
    limit = hidden_limit(ctx)
    if limit is not None:
        out["hidden"] = limit
    s = ctx.curriculum.strategy
    if s is not None:
        if s.learner:
            out["learner"] = s.learner
        for setting in s.settings:
            out[setting.name] = _setting_value(ctx, setting)
    return out


def formative(ctx) -> list[tuple[str, str, str]]:
    f = ctx.curriculum.formative
    return [(skill_name(ctx, t.skill), t.instruction, t.assessment) for t in (f.trains if f else ())]


def formative_settings(ctx) -> list[dict]:
    f = ctx.curriculum.formative
    return [{s.name: _setting_value(ctx, s) for s in t.settings} for t in (f.trains if f else ())]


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
    out = {"heading": (0.0, 2.0 * math.pi), "speed": (0.0, 1.0)}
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
    steps = int(_static(ctx, a.steps, "`steps`")) if a.steps is not None else 1000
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
