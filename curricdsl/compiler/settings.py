"""What a curriculum sets besides its kernels: strategy settings with defaults, assessment starts, the plan of
the formative and summative evaluations, action ranges."""

from __future__ import annotations

from dataclasses import dataclass

from curricdsl.check.stages import hand_over_of, lines_by_skill, needs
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
class HandOverSpec:
    """`start at hand-over to SKILL from SOURCE`: the states where the hierarchy, run from the source's starts,
    first picks the skill (`compiled.hands_over(skill)` is the pass test that stops there)."""

    skill: str  # as hierarchy_skills spells it
    source: str  # the assessment whose starts the hierarchy runs from


@dataclass(frozen=True)
class AssessmentSpec:
    name: str
    sheep: SheepStart  # the first layout's
    shepherd: ShepherdStart
    steps: int
    episodes: int
    pass_rate: float
    layouts: tuple[tuple[SheepStart, ShepherdStart], ...] = ()  # every start line's; one drawn per episode
    hand_over: HandOverSpec | None = None  # for a hand-over start; sheep, shepherd and layouts: the source's


@dataclass(frozen=True)
class FormativeLine:
    """One `train` line: its name (`as NAME`, else the instruction's), what it trains, its own settings, and
    the line whose final population it starts from (`after`)."""

    name: str
    skill: str
    instruction: str
    assessment: str
    settings: dict
    after: str | None
    line: int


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
    assessments: tuple[str, ...] = ()  # `summative on a, b`: every variant is evaluated on each; a is `assessment`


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
    return [_line_settings(ctx, t) for t in (f.trains if f else ())]


def _line_settings(ctx, t: A.Train) -> dict:
    return {k: int(v) if k in INT_SETTINGS else v for k, v in written_settings(ctx, t.settings).items()}


def formative_lines(ctx) -> list[FormativeLine]:
    f = ctx.curriculum.formative
    return [FormativeLine(t.line_name, skill_name(ctx, t.skill), t.instruction, t.assessment, _line_settings(ctx, t),
                          t.after, t.span.line) for t in (f.trains if f else ())]


def hierarchy_lines(ctx, plan: emit.Plan) -> dict[str, str]:
    """hierarchy skill (as spelt in hierarchy_skills) -> the line whose networks the hierarchy uses for it."""
    paths = {skill_name(ctx, t.skill): ctx.refs[id(t.skill)] for t in ctx.lines.values() if id(t.skill) in ctx.refs}
    lines = lines_by_skill(ctx)
    return {skill: lines[paths[skill]] for skill in plan.hierarchy_skills if skill in paths}


def line_needs(ctx) -> dict[str, tuple[str, ...]]:
    """line -> the lines whose networks it needs before it trains (curricdsl.check.stages.needs)."""
    lines = lines_by_skill(ctx)
    return {name: tuple(needs(ctx, t, lines)) for name, t in ctx.lines.items()}


def summative(ctx, plan: emit.Plan) -> SummativeSpec | None:
    s = ctx.curriculum.summative
    if s is None:
        return None
    return SummativeSpec(
        assessment=s.assessment, assessments=tuple(s.assessments or (s.assessment,)),
        hierarchy_skills=plan.hierarchy_skills, concurrent=plan.concurrent,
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
    hand_over, layouts = _hand_over(ctx, a), _layouts(ctx, a)
    steps = int(_static(ctx, a.steps, "`steps`")) if a.steps is not None else DEFAULT_STEPS
    episodes = int(_static(ctx, a.episodes, "`episodes`")) if a.episodes is not None else DEFAULT_EPISODES
    rate = _static(ctx, a.pass_rate, "the pass rate") if a.pass_rate is not None else DEFAULT_PASS_RATE
    return AssessmentSpec(a.name, layouts[0][0], layouts[0][1], steps, episodes, rate, layouts, hand_over)


def _hand_over(ctx, a: A.Assessment) -> HandOverSpec | None:
    h = hand_over_of(ctx, a.name)
    return HandOverSpec(skill_name(ctx, h.skill), h.source) if h is not None else None


def _layouts(ctx, a: A.Assessment) -> tuple[tuple[SheepStart, ShepherdStart], ...]:
    """Every start line's (sheep, shepherd); a hand-over start's are its source's (the checker refused cycles)."""
    seen = set()
    while hand_over_of(ctx, a.name) is not None and a.name not in seen:
        seen.add(a.name)
        a = ctx.assessments[hand_over_of(ctx, a.name).source]
    return tuple(_layout(ctx, start.placements) for start in a.starts) or (_layout(ctx, ()),)


def _layout(ctx, placements) -> tuple[SheepStart, ShepherdStart]:
    sheep, shepherd = default_starts(ctx.world or WorldSettings())
    for p in placements:
        if p.entity == "sheep":
            sheep = _sheep_start(ctx, p)
        elif p.entity == "shepherd":
            shepherd = _shepherd_start(ctx, p)
    return sheep, shepherd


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
    """An assessment as plain data (run fingerprints hash it): its first layout, steps, episodes and pass rate,
    then its other layouts and its hand-over when it has them, so that an assessment of one layout and no
    hand-over gives the data it gave before layouts existed."""
    data = {"sheep": spec.sheep.model_dump(), "shepherd": spec.shepherd.model_dump(), "steps": spec.steps,
            "episodes": spec.episodes, "pass_rate": spec.pass_rate}
    if len(spec.layouts) > 1:
        data["layouts"] = [[sheep.model_dump(), shepherd.model_dump()] for sheep, shepherd in spec.layouts]
    if spec.hand_over is not None:
        data["hand_over"] = {"skill": spec.hand_over.skill, "source": spec.hand_over.source}
    return data
