"""Values: numbers known before a run are computed, finite, and in the ranges of the models that take them.

World parameters against sim.settings.WorldSettings; step counts, held-out episodes and pass rates against
curricdsl.schema.AssessmentSettings; network limits against TrainSettings; action ranges against the
learner's (curricdsl.schema.ACTIONS); starts as sim.starts takes them (as many given positions as sheep).
Consts are computed in dependency order (never recursively), so a chain of any length has a value; every
part of a run-time expression that the compiler folds must be finite (curricdsl.check.folding).
"""

from __future__ import annotations

import math

from typing import Annotated

from pydantic import BaseModel, TypeAdapter, ValidationError

from curricdsl.check.context import Context
from curricdsl.check.folding import Folder, shown
from curricdsl.check.revisions import each_body
from curricdsl.check.scale import scale
from curricdsl.check.scope import (STATIC_WORLD, cycle_text, decision_expressions, dependency_order, item_expressions,
                                   walk_expr)
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.schema import ACTIONS, AssessmentSettings, TrainSettings
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings

NETWORK_LIMITS = {"hidden": TrainSettings}  # a limit of the entry's `network` line -> the model of its field


def values(ctx: Context) -> None:
    order = _const_order(ctx)
    _world(ctx, _consts(ctx, order, {}, world=False))
    _consts(ctx, order, ctx.static, world=True)
    _entry(ctx)
    for a in ctx.curriculum.assessments:
        _assessment(ctx, a)
    scale(ctx)
    _run_time(ctx)


# ---------------------------------------------------------------- known before the run


def known(ctx: Context, expr, what: str, folder: Folder | None = None):
    """The value of an expression that must be known before the run, or None (reported: E038 for a def that
    reads a run-time name; E062 for a value that stops being finite)."""
    folder = folder or Folder(ctx, world=True)
    value = folder.site(expr)
    if value is None and folder.runtime is not None:
        call, name, quantity = folder.runtime
        ctx.report(error("E038", f"`{name}` reads `{quantity}`, which changes during a run, but {what} must be known "
                                 "before it", call.span, "use numbers, consts and world parameters here"))
    return value


def _const_order(ctx: Context) -> list[str]:
    graph = {name: [n.id for n in walk_expr(c.value) if isinstance(n, A.Name) and n.id in ctx.consts]
             for name, c in ctx.consts.items()}
    order, cycles = dependency_order(graph)
    for path in cycles:
        ctx.report(error("E034", f"const `{path[0]}` is defined in terms of itself"
                                 + (f" ({cycle_text(path)})" if len(path) > 1 else ""),
                         ctx.consts[path[0]].name_span, "give it a value that does not depend on itself"))
    return order


def _consts(ctx: Context, order: list[str], table: dict, world: bool) -> dict:
    """The consts' values into `table`, each after those it uses. Without the world (to give the world's
    parameters their values) nothing is reported; with it, problems are."""
    folder = Folder(ctx, world=world, consts=table, report=world)
    for name in order:
        const = ctx.consts[name]
        value = known(ctx, const.value, f"the const `{name}`", folder) if world else folder.site(const.value)
        if isinstance(value, float) and math.isfinite(value):
            table[name] = value
    return table


# ---------------------------------------------------------------- the world


def _world(ctx: Context, consts: dict) -> None:
    goal = ctx.curriculum.goal
    world = goal.world if goal is not None else None
    if world is None:
        ctx.world = WorldSettings()
        return
    folder = Folder(ctx, world=False, consts=consts)
    given, spans, valueless = {}, {}, []
    for p in world.params:
        if p.name not in WorldSettings.model_fields:
            ctx.report(error("E026", f"the world `{world.name}` has no parameter `{p.name}`", p.name_span,
                             did_you_mean(p.name, WorldSettings.model_fields) or
                             "its parameters: " + ", ".join(WorldSettings.model_fields)))
            continue
        if p.name in spans:
            ctx.report(error("E024", f"world parameter `{p.name}` is given twice", p.name_span,
                             "keep one of them", related=[("the first one", spans[p.name][0])]))
            continue
        spans[p.name] = (p.name_span, p.value)
        value = folder.site(p.value)
        if not isinstance(value, float):  # None: said here (E038) or by the names (E020); a vector or a truth: E033
            if value is None:
                _world_unknown(ctx, p)
            valueless.append(p.name)
            continue
        given[p.name] = value
    where = spans.get("n", spans.get("N", (None, world)))[1].span  # where the check across fields (n < N) points
    across = {None: "valid range: 0 <= n < N (n = 0 only with N = 1)" + "".join(
        f"; `{name}` is not given: it is its default, {WorldSettings.model_fields[name].default}"
        for name in ("n", "N") if name not in spans)}
    ranges = {"n": "from 0 to N - 1" + (f" = {shown(given['N'] - 1)}" if _whole(given.get("N")) else "")}
    if valueless:  # the world is not known; its rule across fields would judge a default the user did not write
        fields_valid(ctx, WorldSettings, given, spans, "world parameter `{name}`", ranges=ranges)
        ctx.world = None
        return
    ctx.world = validated(ctx, WorldSettings, given, spans, "world parameter `{name}`", where, across=across,
                          ranges=ranges)


def _whole(value) -> bool:
    return isinstance(value, float) and value.is_integer() and value >= 1


def _world_unknown(ctx: Context, p: A.Param) -> None:
    """Why a world parameter has no value: it names another world parameter, or a const that does."""
    for node in walk_expr(p.value):
        if isinstance(node, A.Name) and (node.id in STATIC_WORLD or node.id in ctx.consts):
            ctx.report(error("E038", f"the world parameter `{p.name}` uses `{node.id}`, which needs the world's "
                                     "own parameters", node.span,
                             "write a number, or a const made of numbers, for a world parameter"))
            return


def validated(ctx: Context, model: type[BaseModel], given: dict, spans: dict, what: str, where: A.Span,
              across: dict | None = None, words: dict | None = None, ranges: dict | None = None):
    """model(**given), or None with each of its validation errors reported at the value's place (spans[name]:
    (name span, value expression)). `what` names a field, e.g. "world parameter `{name}`" (`words` maps a
    field to how the curriculum writes it); `where` is the place of an error across fields, and across[field]
    (None: the model's own) its hint. Limits are read from the model's fields; ranges[field] words a limit the
    field's metadata cannot hold (one set by another field)."""
    try:
        return model(**given)
    except ValidationError as exc:
        _report(ctx, model, given, spans, what, where, [(p["loc"][0] if p["loc"] else None, p) for p in exc.errors()],
                across or {}, words or {}, ranges or {})
        return None


def fields_valid(ctx: Context, model: type[BaseModel], given: dict, spans: dict, what: str,
                 words: dict | None = None, ranges: dict | None = None) -> bool:
    """Each given value against its own field's type and limits alone, no rule across fields: for a model some
    of whose values are not known. Reports as `validated` does; whether every value passed."""
    problems = []
    for name, value in given.items():
        field = model.model_fields[name]
        try:
            TypeAdapter(Annotated[field.annotation, field]).validate_python(value)
        except ValidationError as exc:
            problems += [(name, p) for p in exc.errors()]
    _report(ctx, model, given, spans, what, None, problems, {}, words or {}, ranges or {})
    return not problems


def _report(ctx, model, given, spans, what, where, problems, across, words, ranges) -> None:
    for name, problem in problems:
        span = spans[name][1].span if name in spans else where
        label = what.format(name=words.get(name, name))
        field = _Field(model, name, words.get(name, name), ranges.get(name))
        ctx.report(_invalid(field, given.get(name), problem, label, span, across.get(name, "")))


class _Field:
    """What a diagnostic says of a model's field: how the curriculum writes it, its limits in words, its default."""

    def __init__(self, model, name, word, range_words):
        self.name, self.word = name, word
        self.info = model.model_fields.get(name) if name else None
        self.limits = range_words or limits(model, name)


_SWITCH = ("bool_type", "bool_parsing")
_WHOLE = ("int_from_float", "int_type", "int_parsing")


def _invalid(field: _Field, value, problem, label: str, span, across: str):
    """A model's validation error in the words of the curriculum: what is wrong, the allowed values, a hint;
    never pydantic's own text (only a rule across fields, which the model words itself, keeps its message)."""
    kind = problem["type"]
    message = problem["msg"].removeprefix("Value error, ")
    if kind in _SWITCH:
        default = 1 if field.info is not None and field.info.default else 0
        return error("E060", f"{label} is a switch: 1 (on) or 0 (off), not {shown(value)}", span,
                     f"write `{field.word} = 1` to turn it on, `{field.word} = 0` to turn it off "
                     f"(without it: {default}, {'on' if default else 'off'})")
    if kind in _WHOLE:
        return error("E061", f"{label} must be a whole number, not {shown(value)}", span,
                     f"valid: {field.limits or 'a whole number'}")
    if kind in ("literal_error", "enum"):
        return error("E056", f"{label} must be {message.removeprefix('Input should be ')}", span)
    if field.name is None or kind == "value_error":  # a rule across fields: its message says it all
        return error("E060", message, span, across)
    shown_value = "" if value is None else f" = {shown(value)}"
    if not field.limits:  # no limits to give (no field has none and fails): say what is wrong, in our words
        return error("E060", f"{label}{shown_value} is not a value it can take", span, across)
    return error("E060", f"{label}{shown_value} is out of range: it must be {field.limits}", span,
                 f"valid: {field.limits}")


def limits(model: type[BaseModel], name: str | None) -> str:
    """A field's limits in words, from its metadata: 'from 1 to 1000', 'in (0, 1]', 'at least 3'."""
    field = model.model_fields.get(name) if name else None
    if field is None:
        return ""
    bounds = {attr: getattr(m, attr) for m in field.metadata for attr in ("ge", "gt", "le", "lt")
              if getattr(m, attr, None) is not None}
    low = ("[", bounds["ge"]) if "ge" in bounds else ("(", bounds["gt"]) if "gt" in bounds else None
    high = ("]", bounds["le"]) if "le" in bounds else (")", bounds["lt"]) if "lt" in bounds else None
    if low and high:
        if low[0] == "[" and high[0] == "]":
            return f"from {shown(low[1])} to {shown(high[1])}"
        return f"in {low[0]}{shown(low[1])}, {shown(high[1])}{high[0]}"
    if low:
        return f"at least {shown(low[1])}" if low[0] == "[" else f"above {shown(low[1])}"
    if high:
        return f"at most {shown(high[1])}" if high[0] == "]" else f"below {shown(high[1])}"
    return ""


# ---------------------------------------------------------------- the entry


def _entry(ctx: Context) -> None:
    entry = ctx.curriculum.entry
    if entry is None:
        return
    for action in entry.actions:
        low, high = (known(ctx, b, f"the range of `{action.name}`") for b in (action.low, action.high))
        if not isinstance(low, float) or not isinstance(high, float) or action.name not in ACTIONS:
            continue
        lo, hi, text, _ = ACTIONS[action.name]
        if abs(low - lo) > 1e-9 or abs(high - hi) > 1e-9:
            ctx.report(error("E045", f"the learner acts on `{action.name}` in {text}, not [{shown(low)}, "
                                     f"{shown(high)}]: it cannot map its outputs into another range",
                             action.span, f"write `{action.name} in {text}`" + (
                                 "; to keep the shepherd slow, reward or punish its speed in an instruction"
                                 if action.name == "speed" else "")))
    for limit in entry.limits:
        model = NETWORK_LIMITS.get(limit.name)
        value = known(ctx, limit.value, f"the network limit `{limit.name}`")
        if model is not None and value is not None:
            validated(ctx, model, {limit.name: value}, {limit.name: (limit.name_span, limit.value)},
                      "the network limit `{name}`", limit.span)


# ---------------------------------------------------------------- assessments


def _assessment(ctx: Context, a: A.Assessment) -> None:
    given, spans = {}, {}
    for name in AssessmentSettings.model_fields:
        expr = getattr(a, name)
        if expr is None:
            continue
        value = known(ctx, expr, f"`{name}` of assessment `{a.name}`")
        if value is not None:
            given[name], spans[name] = value, (expr.span, expr)
    validated(ctx, AssessmentSettings, given, spans, f"`{{name}}` of assessment `{a.name}`", a.name_span,
              words={"pass_rate": "pass rate"})
    for p in (p for start in a.starts for p in start.placements):
        for expr in _placement_exprs(p):
            known(ctx, expr, f"a start of assessment `{a.name}`")
        _region(ctx, p.region)
        if p.entity == "sheep" and p.how == "at" and ctx.world is not None and len(p.points) != ctx.world.N:
            ctx.report(error("E051", f"the start gives {len(p.points)} sheep position"
                                     f"{'' if len(p.points) == 1 else 's'}, but the world has N = {ctx.world.N} sheep",
                             p.span, f"give one position per sheep ({ctx.world.N}), or place them with "
                                     "`sheep scattered in box(...)`"))


def _placement_exprs(p: A.Placement):
    if p.region is not None:
        yield from p.region.children()
    for point in p.points:
        yield point.x
        yield point.y


def _region(ctx: Context, region) -> None:
    folder = Folder(ctx, world=True, report=False)  # each coordinate was folded (and reported) above
    if isinstance(region, A.Box):
        x0, y0, x1, y1 = (folder.site(e) for e in (region.x0, region.y0, region.x1, region.y1))
        if all(isinstance(v, float) for v in (x0, y0, x1, y1)) and (x0 >= x1 or y0 >= y1):
            ctx.report(error("E060", f"box({shown(x0)}, {shown(y0)}, {shown(x1)}, {shown(y1)}) is empty", region.span,
                             "write box(x0, y0, x1, y1) with x0 < x1 and y0 < y1"))
    elif isinstance(region, A.Disc):
        r = folder.site(region.r)
        if isinstance(r, float) and r <= 0:
            ctx.report(error("E060", f"a disc's radius must be positive, not {shown(r)}", region.r.span,
                             "write disc(cx, cy, r) with r > 0; for one position, write `at (x, y)`"))


# ---------------------------------------------------------------- run-time expressions


def _run_time(ctx: Context) -> None:
    """The folded parts of every expression evaluated during a run are finite (E062 where one is not)."""
    folder = Folder(ctx, world=False)
    c = ctx.curriculum
    for expr in _run_time_roots(c):
        folder.site(expr)
    for d in c.defs:
        folder.site(d.body, lets=d.params)  # its parameters are unknown here: only its own constant parts
    each_body(ctx, lambda name, body: _body(folder, body))


def _body(folder: Folder, body) -> None:
    lets: set[str] = set()
    for item in body:
        for expr in item_expressions(item):
            folder.site(expr, lets)
        if isinstance(item, A.Let):
            lets.add(item.name)


def _run_time_roots(c: A.Curriculum):
    if c.entry is not None:
        yield from c.entry.senses
        yield from c.entry.frames
    stack = list(c.analysis.skills) if c.analysis else []
    while stack:
        skill = stack.pop()
        if skill.measure is not None:
            yield skill.measure
        stack.extend(skill.subskills)
    yield from decision_expressions(c)
