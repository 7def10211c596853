"""Values: numbers known before a run (world parameters, settings, step limits) are in their valid ranges."""

from __future__ import annotations

import math

from pydantic import ValidationError

from curricdsl.check.context import Context
from curricdsl.check.scope import CONSTANTS
from curricdsl.diagnostics import did_you_mean, error
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings

INT, FLOAT, WORD = "int", "float", "word"

# Strategy (and per-`train`) settings: key -> (kind, low, high or words, meaning). parents <= population too.
SETTINGS: dict[str, tuple] = {
    "population": (INT, 4, 100_000, "networks per generation"),
    "generations": (INT, 1, 100_000, "generations of evolution"),
    "parents": (INT, 3, 100_000, "survivors kept as parents each generation (at least 3 for DE)"),
    "runs": (INT, 1, 1_000, "independent runs per skill"),
    "hidden": (INT, 1, 1_000, "hidden units of the network"),
    "episodes": (INT, 1, 100_000, "training episodes per network and generation"),
    "seed": (INT, 0, 2**32 - 1, "seed of the first run"),
    "resample": (WORD, ("fixed", "fresh"), None, "fixed: the same training starts every generation"),
    "repair": (WORD, ("clip", "reflect", "random"), None, "how a rate that leaves [0, 1] is brought back"),
    "diversity": (WORD, ("none", "dedupe", "restart", "both"), None, "guard against a population of clones"),
    "nonfinite": (WORD, ("error", "worst"), None, "a non-finite reward stops the run (error) or scores worst"),
}
ASSESSMENT_RANGES = {"steps": (INT, 1, 1_000_000), "episodes": (INT, 1, 100_000)}
NETWORK_LIMITS = {"hidden": (INT, 1, 1_000)}
ACTION_RANGES = {"heading": (0.0, 2 * math.pi, "[0, 2*pi]"), "speed": (0.0, 1.0, "[0, 1]")}


def _n(value: float) -> str:
    """A number for a message: whole numbers in full, others short."""
    if math.isfinite(value) and value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return f"{value:g}"


class NotStatic(Exception):
    """The expression has no value before a run (already reported, or a run-time name)."""


def values(ctx: Context) -> None:
    _world(ctx)
    for const in ctx.curriculum.consts:
        if const.name not in ctx.static:
            value = _value(ctx, const.value)
            if value is not None and const.name in ctx.consts and ctx.consts[const.name] is const:
                ctx.static[const.name] = value
    _entry(ctx)
    for a in ctx.curriculum.assessments:
        _assessment(ctx, a)
    strategy = ctx.curriculum.strategy
    settings = _settings(ctx, strategy.settings if strategy else ())
    formative = ctx.curriculum.formative
    for train in formative.trains if formative else ():
        _settings(ctx, train.settings, inherited=settings)
    _hidden_fits(ctx, settings)


# ---------------------------------------------------------------- static evaluation


def static_value(ctx: Context, expr, active: frozenset = frozenset()) -> float:
    """The value of an expression made of numbers, consts and world parameters; raises NotStatic."""
    if isinstance(expr, A.Number):
        return expr.value
    if isinstance(expr, A.Name):
        return _static_name(ctx, expr, active)
    if isinstance(expr, A.Unary):
        return -static_value(ctx, expr.operand, active)
    if isinstance(expr, A.Binary):
        left, right = static_value(ctx, expr.left, active), static_value(ctx, expr.right, active)
        try:
            return _ARITH[expr.op](left, right)
        except (ZeroDivisionError, OverflowError, ValueError):
            ctx.report(error("E062", f"`{expr.op}` has no value here ({_n(left)} {expr.op} {_n(right)})", expr.span,
                             "check the numbers: division by zero or an overflow"))
            raise NotStatic from None
    if isinstance(expr, A.Call) and expr.func in _FUNCS and len(expr.args) >= 1:
        args = [static_value(ctx, a, active) for a in expr.args]
        try:
            return float(_FUNCS[expr.func](*args))
        except (ValueError, TypeError, OverflowError, ZeroDivisionError):
            ctx.report(error("E062", f"`{expr.func}` has no value for these arguments", expr.span))
            raise NotStatic from None
    raise NotStatic


_ARITH = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": lambda a, b: a / b,
          "**": lambda a, b: float(a ** b) if not (a < 0 and b != int(b)) else math.sqrt(-1)}
_FUNCS = {"abs": abs, "sqrt": math.sqrt, "exp": math.exp, "log": math.log, "cos": math.cos, "sin": math.sin,
          "atan2": math.atan2, "min": min, "max": max, "clip": lambda x, lo, hi: min(max(x, lo), hi)}


def _static_name(ctx: Context, expr: A.Name, active: frozenset) -> float:
    name = expr.id
    if name in CONSTANTS:
        return CONSTANTS[name]
    if name in ctx.static:
        return ctx.static[name]
    if name in ctx.consts:
        if name in active:
            ctx.report(error("E034", f"const `{name}` is defined in terms of itself", ctx.consts[name].name_span,
                             "give it a value that does not depend on itself"))
            raise NotStatic
        value = static_value(ctx, ctx.consts[name].value, active | {name})
        ctx.static[name] = value
        return value
    if ctx.world is not None and name == "f_N":
        return ctx.world.f_N
    if ctx.world is not None and name in WorldSettings.model_fields:
        return float(getattr(ctx.world, name))
    raise NotStatic


def _value(ctx: Context, expr) -> float | None:
    try:
        return static_value(ctx, expr)
    except NotStatic:
        return None
    except RecursionError:
        return None


# ---------------------------------------------------------------- the world


def _world(ctx: Context) -> None:
    goal = ctx.curriculum.goal
    world = goal.world if goal is not None else None
    if world is None:
        ctx.world = WorldSettings()
        return
    given, spans = {}, {}
    for p in world.params:
        if p.name not in WorldSettings.model_fields:
            ctx.report(error("E026", f"the world `{world.name}` has no parameter `{p.name}`", p.name_span,
                             did_you_mean(p.name, WorldSettings.model_fields) or
                             "its parameters: " + ", ".join(WorldSettings.model_fields)))
            continue
        if p.name in given:
            ctx.report(error("E024", f"world parameter `{p.name}` is given twice", p.name_span,
                             related=[("the first one", spans[p.name])]))
            continue
        value = _value(ctx, p.value)
        if value is None:
            continue
        kind = WorldSettings.model_fields[p.name].annotation
        if not math.isfinite(value):
            ctx.report(error("E062", f"world parameter `{p.name}` is not a finite number", p.value.span))
            continue
        if kind is int:
            if value != int(value):
                ctx.report(error("E061", f"world parameter `{p.name}` must be a whole number, not {_n(value)}",
                                 p.value.span))
                continue
            value = int(value)
        elif kind is bool:
            value = bool(value)
        given[p.name], spans[p.name] = value, p.name_span
    try:
        ctx.world = WorldSettings(**given)
    except ValidationError as exc:
        for problem in exc.errors():
            if not problem["loc"]:  # the check across fields: n < N
                where = spans.get("n", spans.get("N", world.name_span))
                ctx.report(error("E060", problem["msg"].replace("Value error, ", ""), where,
                                 "valid range: 0 <= n < N (n = 0 only with N = 1)"))
                continue
            name = problem["loc"][0]
            span = spans.get(name, world.name_span)
            shown = given.get(name, f"{WorldSettings.model_fields[name].default} (the default)"
                              if name in WorldSettings.model_fields else "")
            ctx.report(error("E060", f"world parameter `{name}` = {shown} is out of range: "
                                     f"{_range_text(name) or problem['msg']}", span,
                             problem["msg"].replace("Value error, ", "")))
        ctx.world = None


def _range_text(name: str) -> str:
    field = WorldSettings.model_fields.get(name)
    if field is None:
        return ""
    parts = []
    for m in field.metadata:
        for attr, sign in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
            if getattr(m, attr, None) is not None:
                parts.append(f"{sign} {getattr(m, attr)}")
    return "must be " + " and ".join(parts) if parts else ""


# ---------------------------------------------------------------- ranges


def _check_range(ctx: Context, expr, what: str, kind: str, low, high, extra: str = "") -> float | None:
    value = _value(ctx, expr)
    if value is None:
        return None
    if not math.isfinite(value):
        ctx.report(error("E062", f"{what} is not a finite number", expr.span, "use a smaller number"))
        return None
    if kind == INT and value != int(value):
        ctx.report(error("E061", f"{what} must be a whole number, not {_n(value)}", expr.span,
                         f"valid: a whole number from {low} to {high}"))
        return None
    if not low <= value <= high:
        ctx.report(error("E060", f"{what} = {_n(value)} is out of range: it must be from {_n(low)} to {_n(high)}{extra}",
                         expr.span, f"valid range: [{_n(low)}, {_n(high)}]"))
        return None
    return value


def _entry(ctx: Context) -> None:
    entry = ctx.curriculum.entry
    if entry is None:
        return
    for action in entry.actions:
        low, high = _value(ctx, action.low), _value(ctx, action.high)
        if low is None or high is None:
            continue
        if low >= high:
            ctx.report(error("E060", f"the range of `{action.name}` is empty: [{_n(low)}, {_n(high)}]", action.span,
                             "write the lower bound first"))
            continue
        if action.name in ACTION_RANGES:
            lo, hi, text = ACTION_RANGES[action.name]
            if low < lo - 1e-9 or high > hi + 1e-9:
                ctx.report(error("E060", f"`{action.name}` can only range within {text}, not [{_n(low)}, {_n(high)}]",
                                 action.span, f"write `{action.name} in {text}` or a range inside it"))
    for limit in entry.limits:
        if limit.name in NETWORK_LIMITS:
            kind, low, high = NETWORK_LIMITS[limit.name]
            _check_range(ctx, limit.value, f"the network limit `{limit.name}`", kind, low, high)


def _assessment(ctx: Context, a: A.Assessment) -> None:
    for field, (kind, low, high) in ASSESSMENT_RANGES.items():
        expr = getattr(a, field)
        if expr is not None:
            _check_range(ctx, expr, f"`{field}` of assessment `{a.name}`", kind, low, high)
    if a.pass_rate is not None:
        value = _value(ctx, a.pass_rate)
        if value is not None and not 0 < value <= 1:
            ctx.report(error("E060", f"the pass rate of `{a.name}` = {_n(value)} is out of range: it must be in (0, 1]",
                             a.pass_rate.span, "a fraction of the episodes, e.g. `pass rate 0.8` for 80%"))
    for p in a.start:
        _region(ctx, p.region)


def _region(ctx: Context, region) -> None:
    if isinstance(region, A.Box):
        x0, y0, x1, y1 = (_value(ctx, e) for e in (region.x0, region.y0, region.x1, region.y1))
        if None not in (x0, y0, x1, y1) and (x0 >= x1 or y0 >= y1):
            ctx.report(error("E060", f"box({_n(x0)}, {_n(y0)}, {_n(x1)}, {_n(y1)}) is empty", region.span,
                             "write box(x0, y0, x1, y1) with x0 < x1 and y0 < y1"))
    elif isinstance(region, A.Disc):
        r = _value(ctx, region.r)
        if r is not None and r <= 0:
            ctx.report(error("E060", f"a disc's radius must be positive, not {_n(r)}", region.r.span))


def _settings(ctx: Context, settings, inherited: dict | None = None) -> dict:
    found, seen = dict(inherited or {}), {}
    for s in settings:
        if s.name not in SETTINGS:
            ctx.report(error("E052", f"unknown setting `{s.name}`", s.name_span,
                             did_you_mean(s.name, SETTINGS) or "settings: " + ", ".join(SETTINGS)))
            continue
        if s.name in seen:
            ctx.report(error("E024", f"setting `{s.name}` is given twice", s.name_span,
                             related=[("the first one", seen[s.name].name_span)]))
            continue
        seen[s.name] = s
        kind, low, high, _ = SETTINGS[s.name]
        if kind == WORD:
            word = s.value.id if isinstance(s.value, A.Name) else None
            if word not in low:
                ctx.report(error("E056", f"`{s.name}` must be one of: {', '.join(low)}", s.value.span,
                                 did_you_mean(word, low) if word else f"write for example `{s.name} {low[0]}`"))
            else:
                found[s.name] = word
            continue
        value = _check_range(ctx, s.value, f"`{s.name}`", kind, low, high)
        if value is not None:
            found[s.name] = value
    if "parents" in found and "population" in found and found["parents"] > found["population"]:
        where = seen.get("parents") or seen.get("population")
        if where is not None:
            ctx.report(error("E060", f"`parents` = {_n(found['parents'])} is out of range: it must be from 3 to the "
                                     f"population ({_n(found['population'])})", where.value.span,
                             "keep fewer parents than networks"))
    return found


def _hidden_fits(ctx: Context, settings: dict) -> None:
    entry = ctx.curriculum.entry
    limit = next((lim for lim in (entry.limits if entry else ()) if lim.name == "hidden"), None)
    hidden = settings.get("hidden")
    strategy = ctx.curriculum.strategy
    if limit is None or hidden is None or strategy is None:
        return
    most = _value(ctx, limit.value)
    if most is not None and hidden > most:
        where = next(s for s in strategy.settings if s.name == "hidden")
        ctx.report(error("E060", f"`hidden` = {_n(hidden)} is out of range: the entry allows at most {_n(most)} hidden "
                                 "units", where.value.span, f"valid range: [1, {_n(most)}]",
                         related=[("the entry's limit", limit.span)]))
