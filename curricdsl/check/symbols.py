"""Symbol tables: skills, consts, defs, instructions, revisions, assessments; duplicates point at both places."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.revisions import each_body
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.prelude import MAX_NAME, RESERVED, RESERVED_INSTRUCTIONS, SUMMATIVE_ROWS
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME


def symbols(ctx: Context) -> None:
    c = ctx.curriculum
    if c.analysis is not None:
        _skills(ctx, c.analysis.skills, ())
    for const in c.consts:
        _declare(ctx, ctx.consts, const.name, const, "const")
    for d in c.defs:
        _declare(ctx, ctx.defs, d.name, d, "def")
        _params(ctx, d)
    for ins in c.instructions:
        _declare(ctx, ctx.instructions, ins.name, ins, "instruction")
    for rev in c.revisions:
        _declare(ctx, ctx.instructions, rev.name, rev, "instruction", rev.name_span)
    for a in c.assessments:
        _declare(ctx, ctx.assessments, a.name, a, "assessment")
    for train in c.formative.trains if c.formative is not None else ():
        _line(ctx, train)
    _clashes(ctx)
    _long_names(ctx)
    for ins in c.instructions:
        if ctx.instructions.get(ins.name) is ins:  # a second one of the same name (E024) keeps its own body
            ctx.bodies[ins.name] = ins.body
    for rev in c.revisions:
        _revised_body(ctx, rev)
    each_body(ctx, lambda name, body: _labels(ctx, name, body))


def _skills(ctx: Context, skills, parent: tuple[str, ...]) -> None:
    seen: dict[str, A.Skill] = {}
    for skill in skills:
        path = parent + (skill.name,)
        if skill.name in seen:
            ctx.report(error("E024", f"skill `{skill.name}` is defined twice under the same parent", _name_span(skill),
                             "give each sub-skill its own name",
                             related=[(f"the first `{skill.name}`", _name_span(seen[skill.name]))]))
            continue
        seen[skill.name] = skill
        ctx.skills[path] = skill
        ctx.parents[path] = parent or None
        _skills(ctx, skill.subskills, path)


def _declare(ctx: Context, table: dict, name: str, node, what: str, span: A.Span | None = None) -> None:
    if name in table:
        first = table[name]
        ctx.report(error("E024", f"{what} `{name}` is defined twice", span or _name_span(node),
                         "rename one of them or delete the duplicate",
                         related=[(f"the first `{name}` is here", _name_span(first))]))
        return
    table[name] = node


def _line(ctx: Context, train: A.Train) -> None:
    """A formative line's name is `as NAME`, else its instruction's: two lines of one name would share a run."""
    name = train.line_name
    where = train.name_span if train.name is not None else train.instruction_span
    _summative_name(ctx, train, where)
    first = ctx.lines.get(name)
    if first is None:
        ctx.lines[name] = train
        return
    ctx.report(error("E024", f"two formative lines are called `{name}`", where,
                     "name this line with `as NAME` (a line without one is called after its instruction)",
                     related=[(f"the first line called `{name}`", first.name_span if first.name is not None
                               else first.instruction_span)]))


def _summative_name(ctx: Context, train: A.Train, where: A.Span) -> None:
    """A line named like a summative row would make that name (a `reproduces` rate's) mean two rows. (A line
    called after an instruction named `concurrent` is reported once, at the instruction: _clashes.)"""
    name = train.line_name
    if name not in SUMMATIVE_ROWS or (train.name is None and name in RESERVED_INSTRUCTIONS):
        return
    how = "" if train.name is not None else " (a line without `as` is called after its instruction)"
    ctx.report(error("E024", f"the formative line `{name}` takes the name of a summative row{how}", where,
                     f"give the line another name with `as NAME`, e.g. `as {name}_alone`: "
                     f"{', '.join(SUMMATIVE_ROWS[:-1])} and {SUMMATIVE_ROWS[-1]} name the summative's rows"))


def _params(ctx: Context, d: A.Def) -> None:
    seen = set()
    for p in d.params:
        if p in seen:
            ctx.report(error("E024", f"parameter `{p}` appears twice in def `{d.name}`", d.span,
                             "give each parameter its own name"))
        seen.add(p)


def _clashes(ctx: Context) -> None:
    """A const or def must not take a name the language or the world already uses; a def parameter or a let
    must not take one of the language's (curricdsl.prelude.RESERVED: they always mean the built-in)."""
    for table, what in ((ctx.consts, "const"), (ctx.defs, "def")):
        for name, node in table.items():
            if name in BY_NAME or name in RESERVED:
                owner = "the world's vocabulary" if name in BY_NAME else "the language's built-ins"
                ctx.report(error("E024", f"{what} `{name}` takes a name from {owner}", _name_span(node),
                                 f"choose another name for the {what}"))
    for d in ctx.curriculum.defs:
        for p in d.params:
            if p in RESERVED:
                ctx.report(error("E024", f"parameter `{p}` of def `{d.name}` takes a name from the language's "
                                         "built-ins", d.name_span, "choose another name for the parameter"))
    for let in _all_lets(ctx.curriculum):
        if let.name in RESERVED:
            ctx.report(error("E024", f"let `{let.name}` takes a name from the language's built-ins", let.name_span,
                             "choose another name for the let"))
    for name in set(ctx.instructions) & RESERVED_INSTRUCTIONS:  # its kernel would clash with a generated one
        ctx.report(error("E024", f"the instruction name `{name}` is reserved for the summative's concurrent reward",
                         _name_span(ctx.instructions[name]), "choose another name for the instruction"))
    for name in set(ctx.consts) & set(ctx.defs):
        ctx.report(error("E024", f"`{name}` is both a const and a def", _name_span(ctx.defs[name]),
                         "rename one of them", related=[("the const is here", _name_span(ctx.consts[name]))]))


def _all_lets(c: A.Curriculum):
    for ins in c.instructions:
        yield from (item for item in ins.body if isinstance(item, A.Let))
    for rev in c.revisions:
        yield from (e.item for e in rev.edits if isinstance(getattr(e, "item", None), A.Let))


def _declared(c: A.Curriculum):
    """(name, where) of every name a curriculum declares."""
    yield c.name, c.span
    stack = list(c.analysis.skills) if c.analysis else []
    while stack:
        skill = stack.pop()
        yield skill.name, skill.name_span
        stack.extend(skill.subskills)
    for node in (*c.consts, *c.defs, *c.instructions, *c.assessments, *_all_lets(c)):
        yield node.name, node.name_span
    for d in c.defs:
        yield from ((p, d.span) for p in d.params)
    for rev in c.revisions:
        yield rev.name, rev.name_span
    for ins in c.instructions:
        yield from ((r.label, r.span) for r in ins.rules if r.label)
    for rev in c.revisions:
        yield from ((e.item.label, e.item.span) for e in rev.edits
                    if isinstance(getattr(e, "item", None), A.Rule) and e.item.label)
    for train in c.formative.trains if c.formative is not None else ():
        if train.name is not None:
            yield train.name, train.name_span


def _long_names(ctx: Context) -> None:
    """Names become parts of Python identifiers in the generated kernels: at most MAX_NAME characters."""
    for name, span in _declared(ctx.curriculum):
        if len(name) > MAX_NAME:
            ctx.report(error("E014", f"the name `{name[:20]}...` is {len(name)} characters long; names are at most "
                                     f"{MAX_NAME}", span, "choose a shorter name"))


def _labels(ctx: Context, owner: str, body) -> None:
    seen: dict[str, A.Node] = {}
    for item in body:
        key = item.label if isinstance(item, A.Rule) else None
        if key is None:
            continue
        if key in seen:
            ctx.report(error("E024", f"rule label `{key}` is used twice in `{owner}`", item.span,
                             "labels name rules for revisions: make them unique",
                             related=[("the first rule with this label", seen[key].span)]))
        seen[key] = item


def find_item(body, key) -> int | None:
    """The position in body of the rule labelled `key`, else the let named `key`; an int is the key-th rule."""
    if isinstance(key, int):
        rules = [i for i, item in enumerate(body) if isinstance(item, A.Rule)]
        return rules[key - 1] if 1 <= key <= len(rules) else None
    for i, item in enumerate(body):  # a rule label first, then a let of that name
        if isinstance(item, A.Rule) and item.label == key:
            return i
    for i, item in enumerate(body):
        if isinstance(item, A.Let) and item.name == key:
            return i
    return None


def _revised_body(ctx: Context, rev: A.Revision) -> None:
    """The revision's rules: its base's, with the edits applied in order. Bases are resolved first, by walking
    the chain back without recursion (however long it is). Reports unknown bases, cycles and unknown keys."""
    chain, cycle, seen = [rev], False, {id(rev)}
    while True:
        base = ctx.instructions.get(chain[-1].base)
        if not isinstance(base, A.Revision) or base.name in ctx.bodies:
            break
        if id(base) in seen:
            cycle = True
            break
        chain.append(base)
        seen.add(id(base))
    for r in reversed(chain):
        if r.name not in ctx.bodies and ctx.instructions.get(r.name) is r:
            _apply_edits(ctx, r, cycle)


def _apply_edits(ctx: Context, rev: A.Revision, cycle: bool) -> None:
    base = ctx.instructions.get(rev.base)
    if base is None:
        ctx.report(error("E022", f"`{rev.base}` is not an instruction, so it cannot be revised", rev.base_span,
                         did_you_mean(rev.base, ctx.instructions) or "revise an instruction defined above"))
        return
    body = ctx.bodies.get(rev.base)
    if body is None:  # a cycle of revisions, or a base that could not be resolved (reported there)
        if cycle:
            ctx.report(error("E022", f"revision `{rev.name}` is derived from itself", rev.base_span,
                             "revise the original instruction"))
        return
    body = list(body)
    for edit in rev.edits:
        if isinstance(edit, A.Add):
            body.append(edit.item)
            continue
        at = find_item(body, edit.key)
        if at is None:
            labels = [item.label for item in body if isinstance(item, A.Rule) and item.label]
            lets = [item.name for item in body if isinstance(item, A.Let)]
            count = sum(isinstance(item, A.Rule) for item in body)
            hint = did_you_mean(str(edit.key), labels + lets) if isinstance(edit.key, str) else None
            ctx.report(error("E053", f"`{rev.base}` has no rule or let `{edit.key}`", edit.key_span,
                             hint or f"name a rule by its label or its position (1 to {count}) or a let by its name"))
            continue
        if isinstance(edit, A.Replace):
            body[at] = edit.item
        else:
            del body[at]
    ctx.bodies[rev.name] = tuple(body)


def _name_span(node) -> A.Span:
    """The span of a declaration's name."""
    span = getattr(node, "name_span", None)
    if span is not None and span.line > 0 and span != A.NOWHERE:
        return span
    return node.span
