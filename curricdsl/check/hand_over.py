"""Hand-over starts: `start at hand-over to SKILL from SOURCE` names a skill the summative hierarchy composes
and a source assessment that is not itself a hand-over to that skill (nor, through its sources, to this one);
it is the assessment's one start line, and no summative evaluation is judged on it."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.stages import hand_over_of, hierarchy_hint, hierarchy_paths
from curricdsl.diagnostics import error
from curricdsl.syntax import ast as A


def hand_over(ctx: Context) -> None:
    for a in ctx.curriculum.assessments:
        starts = [s for s in a.starts if s.hand_over is not None]
        for start in starts:
            _alone(ctx, a, start)
            _skill(ctx, start.hand_over)
        if starts and len(a.starts) == 1 and ctx.assessments.get(a.name) is a:
            _source(ctx, a, starts[0].hand_over)
    _not_summative(ctx)


def _alone(ctx: Context, a: A.Assessment, start: A.Start) -> None:
    other = next((s for s in a.starts if s is not start), None)
    if other is not None:
        ctx.report(error("E077", f"assessment `{a.name}` has a hand-over start and another start line", start.span,
                         "a hand-over start is the assessment's only start: put the other layout in an assessment "
                         "of its own", related=[("the other start line", other.span)]))


def _skill(ctx: Context, h: A.HandOver) -> None:
    s = ctx.curriculum.summative
    if s is None or s.hierarchy is None:
        ctx.report(error("E074", "a hand-over start runs the summative hierarchy, but the curriculum has none",
                         h.span, "add `hierarchy: SKILL when CONDITION else SKILL` to the summative"))
        return
    path, chosen = ctx.refs.get(id(h.skill)), hierarchy_paths(ctx)
    if path is not None and path not in chosen:
        hint, related = hierarchy_hint(ctx, "hand over to", [".".join(p) for p in chosen])
        ctx.report(error("E074", f"`{h.skill.text}` is not a skill the hierarchy composes, so nothing hands over "
                                 "to it", h.skill.span, hint, related=related))
    elif path is not None and chosen == [path]:  # the runtime needs another skill's networks to act first
        ctx.report(error("E074", f"`{h.skill.text}` is the only skill the hierarchy composes: no skill acts before "
                                 "it, so nothing hands over to it", h.skill.span,
                         "give the assessment starts of its own (`start sheep ...; shepherd ...`), or compose a "
                         "skill before it in the hierarchy", related=[("the hierarchy", s.hierarchy.span)]))


def _source(ctx: Context, a: A.Assessment, h: A.HandOver) -> None:
    """The source's starts must not be this assessment's own (a cycle of hand-overs), nor hand-overs to the same
    skill (the hierarchy would pick it at the first step: the same states again)."""
    target, name, seen = ctx.refs.get(id(h.skill)), h.source, [a.name]
    while True:
        inner = hand_over_of(ctx, name)
        if inner is None:
            return
        if name in seen:
            ctx.report(error("E075", f"the hand-over starts of `{a.name}` come round in a cycle "
                                     f"({' -> '.join(seen + [name])})", h.source_span,
                             "start the chain of hand-overs from an assessment of placed sheep and shepherd"))
            return
        if name == h.source and target is not None and ctx.refs.get(id(inner.skill)) == target:
            ctx.report(error("E075", f"`{name}` is itself a hand-over to `{h.skill.text}`: the hierarchy picks the "
                                     "skill at its first step, so it hands over where it starts", h.source_span,
                             "hand over from the assessment that assessment hands over from"))
            return
        seen.append(name)
        name = inner.source


def _not_summative(ctx: Context) -> None:
    s = ctx.curriculum.summative
    if s is None:
        return
    places = list(zip(s.assessments or (s.assessment,), s.assessment_spans or (s.assessment_span,)))
    places += [(x.assessment, x.assessment_span) for x in (s.concurrent, s.baseline)
               if x is not None and x.assessment is not None]
    for name, span in places:
        if hand_over_of(ctx, name) is not None:
            ctx.report(error("E077", f"`{name}` starts at a hand-over, which the hierarchy under judgement makes",
                             span, "judge and train the summative on an assessment of placed sheep and shepherd"))
