"""Stages: formative lines that continue one another (`after`), the chains they make, what each line needs
trained before it, and the line whose networks the summative hierarchy uses for each skill.

A line continues the line it names with `after` from that line's final population, run k from run k: so the
two train one skill with networks of one size and shape (population and hidden units); every line trains the
strategy's runs (a line's own `runs` is E084, check/strategy.py). Lines may branch (two lines after one); the hierarchy follows the first
successor in file order. A line trained on a hand-over start needs the networks of the skills the hierarchy
runs before the hand-over: the hierarchy lines of its other skills.
"""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.folding import shown
from curricdsl.check.scope import cycle_text, dependency_order
from curricdsl.check.strategy import hidden_limit, written_settings
from curricdsl.diagnostics import error
from curricdsl.schema import Strategy
from curricdsl.syntax import ast as A

SHAPE = ("population", "hidden")  # what a population carried from one line to the next must keep


def stages(ctx: Context) -> None:
    chained = _chain_cycles(ctx)
    for name, train in ctx.lines.items():
        before = ctx.lines.get(train.after) if train.after is not None else None
        if before is not None and name not in chained:
            _continues(ctx, train, before)
    _needs_cycles(ctx, chained)


# ---------------------------------------------------------------- what the rest of the tool reads


def successors(ctx: Context) -> dict[str, str]:
    """line -> the first line (in file order) that continues it."""
    out: dict[str, str] = {}
    for name, train in ctx.lines.items():
        if train.after in ctx.lines and train.after != name:
            out.setdefault(train.after, name)
    return out


def lines_by_skill(ctx: Context) -> dict[tuple[str, ...], str]:
    """skill path -> the line whose networks the hierarchy uses for it, for every skill a line trains: the last
    stage of the chain that starts at the first line training the skill, following each line's first
    successor (one pass over the lines)."""
    first: dict[tuple[str, ...], str] = {}
    for name, t in ctx.lines.items():
        path = ctx.refs.get(id(t.skill))
        if path is not None:
            first.setdefault(path, name)
    following, out = successors(ctx), {}
    for path, line in first.items():
        seen = {line}
        while line in following and following[line] not in seen:
            line = following[line]
            seen.add(line)
        out[path] = line
    return out


def hierarchy_paths(ctx: Context) -> list[tuple[str, ...]]:
    """The skills the summative hierarchy composes, in the order the selector first names them."""
    s = ctx.curriculum.summative
    out, selector = [], s.hierarchy if s is not None else None
    while selector is not None:
        path = ctx.refs.get(id(selector.skill))
        if path is not None and path not in out:
            out.append(path)
        selector = selector.else_
    return out


def hierarchy_hint(ctx: Context, verb: str, names: list[str]) -> tuple[str, list]:
    """(hint, related places) of a statement that must name a skill of the hierarchy: the skills it may name;
    when the hierarchy names no skill of the analysis (each already an E021 on its line), what to mend first
    and where, not an empty list."""
    if names:
        return f"{verb} one of: {', '.join(names)}", []
    return (f"the hierarchy names no skill of the analysis yet: correct the skills on its line (see the errors "
            f"there), then {verb} one of them"), [("the hierarchy", ctx.curriculum.summative.hierarchy.span)]


def hand_over_of(ctx: Context, assessment: str) -> A.HandOver | None:
    a = ctx.assessments.get(assessment)
    start = a.starts[0] if a is not None and len(a.starts) == 1 else None
    return start.hand_over if start is not None else None


def hand_over_skills(ctx: Context, assessment: str) -> list[tuple[str, ...]]:
    """The hierarchy skills whose networks make an assessment's hand-over starts (through its sources, if
    they are hand-over starts too): every skill but the one handed over to, at each step."""
    out, seen, name = [], set(), assessment
    while name not in seen:
        seen.add(name)
        h = hand_over_of(ctx, name)
        if h is None:
            break
        target, paths = ctx.refs.get(id(h.skill)), hierarchy_paths(ctx)
        if target not in paths:
            break  # not a skill of the hierarchy (E074)
        out += [p for p in paths if p != target and p not in out]
        name = h.source
    return out


def needs(ctx: Context, train: A.Train, lines: dict | None = None) -> list[str]:
    """The lines whose networks a line needs before it trains: the line it continues, and for a hand-over
    start the hierarchy lines of the skills that run before the hand-over. `lines`: lines_by_skill(ctx), when
    the caller asks for many."""
    out = [train.after] if train.after in ctx.lines else []
    skills = hand_over_skills(ctx, train.assessment)
    if skills:
        lines = lines_by_skill(ctx) if lines is None else lines
    for path in skills:
        line = lines.get(path)
        if line is not None and line not in out:
            out.append(line)
    return out


def network_settings(ctx: Context, train: A.Train) -> dict:
    """population and hidden units of a line's networks: its own settings over the strategy's, the entry's
    hidden limit the default (and the most), as the learner resolves them."""
    s = ctx.curriculum.strategy
    written = written_settings(ctx, s.settings if s is not None else ()) | written_settings(ctx, train.settings)
    limit = hidden_limit(ctx)
    out = {name: written.get(name, Strategy.model_fields[name].default) for name in SHAPE}
    if limit is not None:
        out["hidden"] = min(written.get("hidden", limit), limit)
    return out


# ---------------------------------------------------------------- the checks


def _chain_cycles(ctx: Context) -> set[str]:
    graph = {name: [t.after] if t.after in ctx.lines else [] for name, t in ctx.lines.items()}
    _, cycles = dependency_order(graph)
    on_cycle = set()
    for path in cycles:
        on_cycle |= set(path)
        train = ctx.lines[path[0]]
        what = "continues itself" if len(path) == 1 else f"is on a cycle of `after`s ({cycle_text(path)})"
        ctx.report(error("E071", f"line `{path[0]}` {what}", train.after_span,
                         "a stage starts from the networks of a line trained before it: start the chain with a line "
                         "without `after`"))
    return on_cycle


def _continues(ctx: Context, train: A.Train, before: A.Train) -> None:
    name, first = train.line_name, before.line_name
    path, earlier = ctx.refs.get(id(train.skill)), ctx.refs.get(id(before.skill))
    if path is not None and earlier is not None and path != earlier:
        ctx.report(error("E073", f"line `{name}` trains `{'.'.join(path)}`, but the line it continues, `{first}`, "
                                 f"trains `{'.'.join(earlier)}`", train.after_span,
                         "a chain trains one skill: continue a line of the same skill",
                         related=[(f"line `{first}`", before.span)]))
        return
    mine, theirs = network_settings(ctx, train), network_settings(ctx, before)
    for setting in SHAPE:
        if mine[setting] != theirs[setting]:
            ctx.report(error("E072", f"line `{name}` has {setting} {shown(mine[setting])}, but the line it continues, "
                                     f"`{first}`, has {setting} {shown(theirs[setting])}", train.after_span,
                             f"a stage starts from the networks of the line before: give both the same {setting}",
                             related=[(f"line `{first}`", before.span)]))


def _needs_cycles(ctx: Context, chained: set[str]) -> None:
    """A line whose hand-over starts need its own networks (a stage of the hierarchy line of a skill that runs
    before the hand-over) cannot be trained."""
    lines = lines_by_skill(ctx)
    graph = {name: [n for n in needs(ctx, t, lines) if n not in chained] for name, t in ctx.lines.items()
             if name not in chained}
    _, cycles = dependency_order(graph)
    for path in cycles:
        name = next((n for n in path if hand_over_of(ctx, ctx.lines[n].assessment) is not None), path[0])
        train = ctx.lines[name]
        users = {lines.get(p): ".".join(p) for p in hand_over_skills(ctx, train.assessment)}
        line = next((n for n in path if n in users), name)
        skill = users.get(line, "?")
        whose = f"its own networks: it is the hierarchy's line for `{skill}`" if line == name else \
            f"the networks of line `{line}`, the hierarchy's line for `{skill}`, which needs it trained first " \
            f"({cycle_text(path)})"
        ctx.report(error("E076", f"line `{name}` trains on `{train.assessment}`, whose hand-over starts the hierarchy "
                                 f"makes with {whose}", train.assessment_span,
                         "train it on an assessment whose starts the hierarchy makes without it, or take it out of "
                         "the chain of the skills that run before the hand-over"))
