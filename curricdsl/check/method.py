"""Method: the rules of the Dick-and-Carey model - sections present, leaves measurable, stages consistent."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.scope import BOOLEAN
from curricdsl.check.stages import hierarchy_hint
from curricdsl.check.values import NETWORK_LIMITS
from curricdsl.schema import ACTIONS
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.syntax import ast as A

REQUIRED = (("goal", "1, the instructional goal", "goal:\n    world strombom(N = 20, n = 10)"),
            ("analysis", "2, the instructional analysis", "analysis:\n    skill driving measure dist(gcm, goal)"),
            ("entry", "3, the entry behaviours", "entry:\n    sense shepherd - gcm, bias"),
            ("strategy", "6, the instructional strategy", "strategy:\n    learner spann_r"),
            ("formative", "8, the formative evaluation", "formative:\n    train SKILL with INSTRUCTION on ASSESSMENT"))
PLACEABLE = ("sheep", "shepherd")
LIMITS = tuple(NETWORK_LIMITS)


def method(ctx: Context) -> None:
    _sections(ctx)
    _leaves(ctx)
    _goal(ctx)
    _entry(ctx)
    for a in ctx.curriculum.assessments:
        _assessment(ctx, a)
    _strategy(ctx)
    _formative(ctx)
    _summative(ctx)


def _sections(ctx: Context) -> None:
    c = ctx.curriculum
    for field, step, example in REQUIRED:
        if getattr(c, field) is None:
            ctx.report(error("E049", f"the curriculum has no `{field}` section (Dick-and-Carey step {step})",
                             _header(c), "add, for example:\n    " + example.replace("\n", "\n    ")))
    if c.instructions == () and c.revisions == ():
        ctx.report(error("E049", "the curriculum has no instruction (Dick-and-Carey step 7)", _header(c),
                         "add `instruction NAME teaches SKILL:` with reward rules"))
    if not c.assessments:
        ctx.report(error("E049", "the curriculum has no assessment (Dick-and-Carey step 5)", _header(c),
                         "add `assessment NAME:` with start, steps and pass when"))


def _header(c: A.Curriculum) -> A.Span:
    s = c.span
    return A.Span(file=s.file, line=s.line, column=s.column, end_line=s.line, end_column=s.column + 10)


def _leaves(ctx: Context) -> None:
    for path, skill in ctx.skills.items():
        if skill.is_leaf and skill.measure is None:
            ctx.report(error("E040", f"leaf skill `{'.'.join(path)}` is not measurable", skill.name_span,
                             "decompose it further, or give it a measure: "
                             f"skill {skill.name} measure dist(shepherd, collect_point)"))
        if skill.composite and skill.is_leaf:
            ctx.report(error("E040", f"skill `{skill.name}` ends with `:` but has no sub-skills", skill.name_span,
                             "indent its sub-skills under it, or drop the `:`"))


def _goal(ctx: Context) -> None:
    goal = ctx.curriculum.goal
    if goal is None:
        return
    if goal.world is None:
        ctx.report(error("E049", "the goal names no world", goal.span, "add `world strombom(N = 20, n = 10)`"))
    for extra in goal.extra:
        ctx.report(error("E050", f"the goal has a second `{extra.kind}` line", extra.span,
                         "a goal has one world, one expert and one reproduces line"))


def _entry(ctx: Context) -> None:
    entry = ctx.curriculum.entry
    if entry is None:
        return
    if not entry.senses:
        ctx.report(error("E047", "the entry senses nothing: the learner has no inputs", entry.span,
                         "add `sense shepherd - gcm, shepherd - goal, bias`"))
    for expr in entry.senses:
        if ctx.types.get(id(expr)) == BOOLEAN:
            ctx.report(error("E047", "a sensed quantity must be a scalar or a vector (the network's inputs are "
                                     "numbers)", expr.span, "sense a distance or a relative position instead"))
    for extra in entry.frames[1:]:
        ctx.report(error("E050", "the entry has a second `frame` line", extra.span,
                         "the learner has one frame of reference: keep one angle",
                         related=[("the first one", entry.frames[0].span)]))
    seen = {}
    for action in entry.actions:
        if action.name not in ACTIONS:
            ctx.report(error("E047", f"the learner spann_r cannot act on `{action.name}`", action.name_span,
                             did_you_mean(action.name, ACTIONS) or "its outputs are: " + ", ".join(ACTIONS)))
        elif action.name in seen:
            ctx.report(error("E024", f"action `{action.name}` is given twice", action.name_span,
                             "keep one of them: `act heading in [0, 2 * pi], speed in [0, 1]`",
                             related=[("the first one", seen[action.name].name_span)]))
        seen[action.name] = action
    missing = [name for name in ACTIONS if name not in seen]
    if entry.actions and missing and all(a.name in ACTIONS for a in entry.actions):  # the network always has both outputs: an `act` line states them all
        ctx.report(error("E047", f"the entry does not act on {' and '.join(f'`{m}`' for m in missing)}: the learner "
                                 "spann_r always sets the shepherd's heading and speed", entry.actions[0].span,
                         "write `act " + ", ".join(f"{n} in {r[2]}" for n, r in ACTIONS.items()) + "`"))
    limits = {}
    for limit in entry.limits:
        if limit.name not in LIMITS:
            ctx.report(error("E047", f"unknown network limit `{limit.name}`", limit.name_span,
                             did_you_mean(limit.name, LIMITS) or "the limits are: " + ", ".join(LIMITS)))
        elif limit.name in limits:
            ctx.report(error("E024", f"network limit `{limit.name}` is given twice", limit.name_span,
                             "keep one of them", related=[("the first one", limits[limit.name].name_span)]))
        else:
            limits[limit.name] = limit


def _assessment(ctx: Context, a: A.Assessment) -> None:
    for what, span, _ in a.repeated:
        ctx.report(error("E050", f"assessment `{a.name}` gives `{_statement(what)}` twice", span,
                         "keep one of them"))
    for field, words in (("starts", "start"), ("steps", "steps"), ("passes", "pass when")):
        if not getattr(a, field):
            ctx.report(error("E050", f"assessment `{a.name}` has no `{words}` statement", a.name_span,
                             {"starts": "add `start sheep scattered in box(75, 75, 150, 150); shepherd at (0, 0)`",
                              "steps": "add `steps 500`", "passes": "add `pass when dist(gcm, goal) <= goal_radius`"}
                             [field]))
    for start in a.starts:
        if start.hand_over is None:  # a hand-over start is checked by curricdsl.check.hand_over
            _layout(ctx, a, start.placements)


def _layout(ctx: Context, a: A.Assessment, placements: tuple[A.Placement, ...]) -> None:
    """One start line: the sheep placed, each entity once, the shepherd at one place."""
    placed: dict[str, A.Placement] = {}
    for p in placements:
        if p.entity not in PLACEABLE:
            ctx.report(error("E051", f"cannot place `{p.entity}` at the start", _entity_span(p),
                             did_you_mean(p.entity, PLACEABLE) or "place `sheep` and `shepherd`"))
            continue
        if p.entity in placed:
            ctx.report(error("E051", f"`{p.entity}` is placed twice", _entity_span(p), "keep one placement",
                             related=[("the first placement", placed[p.entity].span)]))
        placed[p.entity] = p
        if p.entity == "shepherd" and p.how in ("scattered", "clustered"):
            ctx.report(error("E051", f"there is one shepherd: it cannot be {p.how}", _entity_span(p),
                             "write `shepherd at (x, y)` or `shepherd in box(x0, y0, x1, y1)`"))
        if p.entity == "shepherd" and p.how == "at" and p.multi:
            ctx.report(error("E051", "there is one shepherd: give one position", p.span,
                             "write `shepherd at (x, y)`"))
    if placements and "sheep" not in placed:
        ctx.report(error("E051", f"assessment `{a.name}` does not place the sheep", placements[0].span,
                         "add `sheep scattered in box(75, 75, 150, 150)`"))


def _statement(tag: str) -> str:
    return {"start_stmt": "start", "steps": "steps", "pass_when": "pass when", "episodes": "episodes",
            "pass_rate": "pass rate"}[tag]


def _entity_span(p: A.Placement) -> A.Span:
    s = p.span
    return A.Span(file=s.file, line=s.line, column=s.column, end_line=s.line, end_column=s.column + len(p.entity))


def _strategy(ctx: Context) -> None:
    s = ctx.curriculum.strategy
    if s is None:
        return
    if s.learner is None:
        ctx.report(error("E049", "the strategy names no learner", s.span, "add `learner spann_r`"))
    for _, span in s.repeated:
        ctx.report(error("E050", "the strategy has more than one `learner` line", span, "keep one",
                         related=[("the first one", s.learner_span)]))


def _formative(ctx: Context) -> None:
    f = ctx.curriculum.formative
    if f is None:
        return
    for train in f.trains:
        path = ctx.refs.get(id(train.skill))
        taught = ctx.teaches.get(train.instruction)
        if path is None or taught is None:
            continue
        if taught != path:
            ctx.report(error("E048", f"instruction `{train.instruction}` teaches `{'.'.join(taught)}`, "
                                     f"not `{'.'.join(path)}`", train.instruction_span,
                             f"train `{'.'.join(taught)}` with it, or use an instruction that teaches "
                             f"`{'.'.join(path)}`"))


def _trained(ctx: Context) -> set[tuple[str, ...]]:
    f = ctx.curriculum.formative
    return {ctx.refs[id(t.skill)] for t in (f.trains if f else ()) if id(t.skill) in ctx.refs}


def _summative(ctx: Context) -> None:
    s = ctx.curriculum.summative
    if s is None:
        return
    for extra in s.extra:
        ctx.report(error("E050", f"the summative has a second `{extra.kind.replace('_compare', '')}` line",
                         extra.span, "keep one"))
    trained = _trained(ctx)
    selector = s.hierarchy
    while selector is not None:
        path = ctx.refs.get(id(selector.skill))
        if path is not None and path not in trained:
            ctx.report(error("E043", f"the hierarchy uses skill `{'.'.join(path)}`, which no formative `train` "
                                     "line trains", selector.skill.span,
                             f"add `train {'.'.join(path)} with INSTRUCTION on ASSESSMENT` to the formative"))
        selector = selector.else_
    _holds(ctx, s)
    if s.concurrent is not None and len(s.concurrent.instructions) < 2:
        ctx.report(error("E054", "a concurrent combination needs two or more instructions", s.concurrent.span,
                         "write `concurrent collect + drive`"))
    elif s.concurrent is not None:
        _combined_once(ctx, s.concurrent)
    goal = ctx.curriculum.goal
    if s.expert is not None:
        expert = goal.expert if goal is not None else None
        if expert is None:
            ctx.report(error("E027", "the summative compares against the expert, but the goal names none",
                             s.expert.span, "add `expert strombom` to the goal"))
        elif s.expert.name is not None and s.expert.name != expert.name:
            ctx.report(error("E027", f"the goal's expert is `{expert.name}`, not `{s.expert.name}`", s.expert.span,
                             f"write `expert` or `expert {expert.name}`"))


def _combined_once(ctx: Context, c: A.Concurrent) -> None:
    """A combination of one instruction named twice is no combination: a sum names each once (`drive + drive`
    is drive doubled), and a switch names two or more (a switch may come back to one: `a when x else b when y
    else a`)."""
    first: dict[str, A.Span] = {}
    spans = c.name_spans or (c.span,) * len(c.instructions)
    for name, span in zip(c.instructions, spans):
        if name in first and (not c.conditions or len(set(c.instructions)) < 2):
            if c.conditions:
                message = f"the concurrent switch names only `{name}`: a combination needs two or more instructions"
                hint = f"switch between two instructions: `concurrent {name} when CONDITION else OTHER`"
            else:
                message = f"the concurrent sum names `{name}` twice: it would pay its reward twice over"
                hint = "name each instruction once: `concurrent collect + drive`"
            ctx.report(error("E054", message, span, hint, related=[("the first one", first[name])]))
            return
        first.setdefault(name, span)


def _holds(ctx: Context, s: A.Summative) -> None:
    """Each hold keeps a skill the hierarchy chooses, one hold per skill."""
    chosen, selector = [], s.hierarchy
    while selector is not None:
        chosen.append(ctx.refs.get(id(selector.skill)))
        selector = selector.else_
    seen: dict[tuple[str, ...], A.Hold] = {}
    for hold in s.holds:
        path = ctx.refs.get(id(hold.skill))
        if s.hierarchy is None:
            ctx.report(error("E082", "a hold keeps a skill of the hierarchy, but the summative has no `hierarchy`",
                             hold.span, "add `hierarchy: SKILL when CONDITION else SKILL` above it"))
            return
        if path is None:
            continue  # not a skill (names reported it)
        if path not in chosen:
            hint, related = hierarchy_hint(ctx, "hold", _chosen_as_written(ctx, s))
            ctx.report(error("E082", f"`{hold.skill.text}` is not a skill the hierarchy chooses, so it cannot be held",
                             hold.skill.span, hint, related=related))
        elif path in seen:
            ctx.report(error("E082", f"a second hold of `{hold.skill.text}`", hold.span,
                             "join the conditions into one hold with `or`",
                             related=[("the first hold", seen[path].span)]))
        seen.setdefault(path, hold)


def _chosen_as_written(ctx: Context, s: A.Summative) -> list[str]:
    """The hierarchy's skills as its line writes them, once each: only those that are skills (a hold of any
    other would be refused too)."""
    out: list[str] = []
    for sel in _selectors(s):
        if ctx.refs.get(id(sel.skill)) is not None and sel.skill.text not in out:
            out.append(sel.skill.text)
    return out


def _selectors(s: A.Summative):
    selector = s.hierarchy
    while selector is not None:
        yield selector
        selector = selector.else_
