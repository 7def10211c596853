"""The plan of a module: every expression of a checked curriculum lowered to IR, with its line and source text."""

from __future__ import annotations

from curricdsl import __version__
from curricdsl.check.memory import SELECTED, once_slots
from curricdsl.compiler import emit, ir
from curricdsl.prelude import RESERVED_INSTRUCTIONS as RESERVED
from curricdsl.syntax import ast as A


def make_plan(c: A.Curriculum, ctx, lines: list[str], path: str, source_hash: str) -> emit.Plan:
    low = ir.Lowerer({name: ctx.static[name] for name in ctx.consts}, ctx.defs)

    def text_of(node) -> str:
        return source_text(lines, node.span, node)

    senses = tuple((low.top(e, ir.Env(sense=True)), e.span.line, text_of(e))
                   for e in (c.entry.senses if c.entry else ()))
    frame = c.entry.frames[0] if c.entry and c.entry.frames else None
    frame = (low.top(frame, ir.Env(sense=True)), frame.span.line, text_of(frame)) if frame is not None else None
    instructions, slots = [], once_slots(ctx)
    for name, body in _instruction_bodies(c, ctx):
        if name in RESERVED:
            raise ir.CompileError(f"the instruction name `{name}` is reserved by the compiler",
                                  hint="rename the instruction")
        emit.ident(name, "reward_")
        kind = "revision" if isinstance(ctx.instructions.get(name), A.Revision) else "instruction"
        own = {clause: slot for (owner, clause), slot in slots.items() if owner == name}
        instructions.append(low.instruction(name, kind, body, text_of, own))
    assessments = tuple((a.name, low.top(a.passes), a.passes.span.line, text_of(a.passes))
                        for a in c.assessments if a.passes is not None)
    hierarchy, skills, h_line, h_text = _hierarchy(c, ctx, low, lines)
    holds = _holds(c, ctx, low, lines, skills)
    s = c.summative
    concurrent = tuple(s.concurrent.instructions) if s is not None and s.concurrent is not None else ()
    switch = tuple(low.top(cond) for cond in s.concurrent.conditions) if concurrent else ()
    return emit.Plan(name=c.name, title=c.title, path=path, source_hash=source_hash, version=__version__,
                     senses=senses, frame=frame, instructions=tuple(instructions), assessments=assessments,
                     hierarchy=hierarchy, hierarchy_line=h_line, hierarchy_text=h_text,
                     hierarchy_skills=skills, concurrent=concurrent, concurrent_switch=switch,
                     concurrent_text=text_of(s.concurrent) if concurrent else "", holds=holds,
                     hands_over=hands_over_names(skills), selected=SELECTED)


def _instruction_bodies(c: A.Curriculum, ctx):
    for ins in c.instructions:
        yield ins.name, ctx.bodies.get(ins.name, ins.body)
    for rev in c.revisions:
        body = ctx.bodies.get(rev.name)
        if body is None:
            raise ir.CompileError(f"revision `{rev.name}` has no resolved body", rev.span)
        yield rev.name, body


def _hierarchy(c: A.Curriculum, ctx, low: ir.Lowerer, lines):
    s = c.summative
    if s is None or s.hierarchy is None:
        return (), (), 0, ""
    skills: list[str] = []
    entries = []
    selector = s.hierarchy
    while selector is not None:
        skill = skill_name(ctx, selector.skill)
        if skill not in skills:
            skills.append(skill)
        cond = low.top(selector.when) if selector.when is not None else None
        entries.append((skills.index(skill), cond, skill))
        selector = selector.else_ if selector.when is not None else None
    return tuple(entries), tuple(skills), s.hierarchy.span.line, source_text(lines, s.hierarchy.span, s.hierarchy)


def _holds(c: A.Curriculum, ctx, low: ir.Lowerer, lines, skills: tuple[str, ...]):
    """(skill index, condition, line, text) of each `hold`, in the order written."""
    s = c.summative
    out = []
    for hold in s.holds if s is not None else ():
        index = skills.index(skill_name(ctx, hold.skill))
        out.append((index, low.top(hold.when), hold.span.line, source_text(lines, hold.when.span, hold.when)))
    return tuple(out)


def hands_over_names(skills: tuple[str, ...]) -> tuple[tuple[int, str], ...]:
    """(skill index, kernel name without `hands_over_`) for every hierarchy skill: its spelling with `.` as `__`,
    or its index where that is no plain name or would name two kernels alike."""
    names = [skill.replace(".", "__") for skill in skills]
    chosen = [n if emit.plain(n) and names.count(n) == 1 else None for n in names]
    for k, name in enumerate(chosen):
        if name is None:
            name = f"skill_{k}"
            while name in chosen:
                name += "_"
            chosen[k] = name
    return tuple(enumerate(chosen))


def skill_name(ctx, ref: A.SkillRef) -> str:
    """A skill as the formative plan spells it (the first `train` line naming the same skill), else as written."""
    path = ctx.refs.get(id(ref))
    f = ctx.curriculum.formative
    for train in f.trains if f else ():
        if path is not None and ctx.refs.get(id(train.skill)) == path:
            return train.skill.text
    return ref.text


def source_text(lines: list[str], span: A.Span, node=None) -> str:
    """The source text of a span on one line, comments dropped and whitespace collapsed; the canonical
    printing of `node` instead when the span's text is not balanced (a span can leave out an opening bracket)."""
    text = _span_text(lines, span)
    if node is not None and (not text or not _balanced(text)):
        from curricdsl.syntax import formatter

        if isinstance(node, A.Rule):
            label = f"{node.label}: " if node.label else ""
            return label + formatter.rule_inline(node)
        if isinstance(node, A.Selector):
            return formatter.selector(node)
        if isinstance(node, A.Concurrent):
            return formatter.concurrent(node)
        return formatter.expr(node)
    return text


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += {"(": 1, "[": 1, ")": -1, "]": -1}.get(ch, 0)
        if depth < 0:
            return False
    return depth == 0


def _span_text(lines: list[str], span: A.Span) -> str:
    if span.line < 1 or span.line > len(lines):
        return ""
    last = min(max(span.end_line, span.line), len(lines))
    parts = []
    for number in range(span.line, last + 1):
        line = lines[number - 1]
        lo = span.column - 1 if number == span.line else 0
        hi = span.end_column - 1 if number == span.end_line else len(line)
        parts.append(line[lo:hi].split("#", 1)[0])
    return " ".join(" ".join(parts).split())
