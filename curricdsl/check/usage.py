"""Usage warnings: unused consts, defs, lets and instructions; skills without objectives; objectives never assessed."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.scope import item_expressions, walk_expr
from curricdsl.diagnostics import warning
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME


def usage(ctx: Context) -> None:
    for name, const in ctx.consts.items():
        if name not in ctx.used and name not in BY_NAME:  # a clash with the vocabulary is E024 already
            ctx.report(warning("W001", f"const `{name}` is never used", const.name_span, "use it or delete it"))
    for name, d in ctx.defs.items():
        if name not in ctx.used:
            ctx.report(warning("W002", f"def `{name}` is never used", d.name_span, "use it or delete it"))
    _instructions(ctx)
    _lets(ctx)
    _objectives(ctx)


def _instructions(ctx: Context) -> None:
    c = ctx.curriculum
    used = set()
    if c.formative is not None:
        used |= {t.instruction for t in c.formative.trains}
    s = c.summative
    if s is not None:
        used |= set(s.concurrent.instructions) if s.concurrent else set()
        used |= {s.baseline.instruction} if s.baseline else set()
    for name, node in ctx.instructions.items():
        if name not in used:
            span = node.name_span
            ctx.report(warning("W003", f"instruction `{name}` is never trained or evaluated", span,
                               f"train it in the formative (`train SKILL with {name} on ASSESSMENT`) or delete it"))


def _lets(ctx: Context) -> None:
    mentioned_in: dict[str, set[str]] = {}  # body -> the names it mentions (a base's asked for by its revisions)
    for name, body in ctx.bodies.items():
        lets = [item for item in body if isinstance(item, A.Let)]
        if not lets:
            continue
        mentioned = _mentioned(mentioned_in, name, body)
        for let in lets:
            if let.name in mentioned:
                continue
            if _owned(ctx, name, let):
                ctx.report(warning("W006", f"let `{let.name}` is never used in `{name}`", let.name_span,
                                   "use it in a rule or delete it"))
            elif _orphaned_by_edits(ctx, mentioned_in, name, let):
                # the base uses it, so it was not reported there; the revision's edits left it idle
                rev = ctx.instructions[name]
                ctx.report(warning("W006", f"let `{let.name}` is no longer used in `{name}` after its edits",
                                   rev.name_span, f"add `remove {let.name}` to the revision, or use it in a rule"))


def _mentioned(cache: dict, name: str, body) -> set[str]:
    names = cache.get(name)
    if names is None:
        names = cache[name] = {n.id for item in body for expr in item_expressions(item)
                               for n in walk_expr(expr) if type(n) is A.Name}
    return names


def _orphaned_by_edits(ctx: Context, cache: dict, name: str, let: A.Let) -> bool:
    """A let a revision inherits that its base uses: the revision removed or replaced every rule using it."""
    rev = ctx.instructions.get(name)
    if not isinstance(rev, A.Revision):
        return False
    base_body = ctx.bodies.get(rev.base)
    return base_body is not None and let.name in _mentioned(cache, rev.base, base_body)


def _owned(ctx: Context, owner: str, let: A.Let) -> bool:
    """Report a let once: in the instruction that wrote it, not again in each revision inheriting it."""
    node = ctx.instructions.get(owner)
    if isinstance(node, A.Instruction):
        return any(item is let for item in node.body)
    return isinstance(node, A.Revision) and any(getattr(e, "item", None) is let for e in node.edits)


def _objectives(ctx: Context) -> None:
    c = ctx.curriculum
    with_objective = {ctx.refs[id(o.skill)] for o in c.objectives if id(o.skill) in ctx.refs}
    for path, skill in ctx.skills.items():
        if skill.is_leaf and path not in with_objective:
            ctx.report(warning("W004", f"skill `{'.'.join(path)}` has no objective", skill.name_span,
                               f'add `objective {".".join(path)}: "What the learner can do."`'))
    assessed = _assessed(ctx)
    for o in c.objectives:
        path = ctx.refs.get(id(o.skill))
        if path is not None and not any(path[: len(a)] == a for a in assessed):
            ctx.report(warning("W005", f"the objective of `{o.skill.text}` is never assessed", o.skill.span,
                               "train the skill (or a skill above it) on an assessment in the formative"))


def _assessed(ctx: Context) -> set[tuple[str, ...]]:
    """Skills some evaluation covers: trained formatively, composed by the hierarchy, or taught by the
    concurrent and baseline instructions of the summative."""
    c = ctx.curriculum
    out = set()
    if c.formative is not None:
        out |= {ctx.refs[id(t.skill)] for t in c.formative.trains if id(t.skill) in ctx.refs}
    s = c.summative
    if s is not None:
        names = list(s.concurrent.instructions if s.concurrent else ()) + ([s.baseline.instruction] if s.baseline
                                                                            else [])
        out |= {ctx.teaches[n] for n in names if ctx.teaches.get(n)}
    return out
