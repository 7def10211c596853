"""Types: scalar, vector, boolean for every expression; built-in and def arity; no recursion among defs.

`typeof(ctx, expr, scope)` is the type checker the compiler reuses; after `check`, `ctx.types[id(node)]` holds
the type of every expression node that could be typed.
"""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.revisions import each_body
from curricdsl.check.scope import (BIAS, BOOLEAN, CONSTANTS, FUNCTIONS, SCALAR, VECTOR, Scope, Site, cycle_text,
                                   def_calls, dependency_order, instruction_sites, section_sites, vocabulary_kind)
from curricdsl.diagnostics import error
from curricdsl.prelude import ARITHMETIC
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME

_ARTICLE = {SCALAR: "a scalar", VECTOR: "a vector", BOOLEAN: "a boolean"}


def types(ctx: Context) -> None:
    order, _ = _def_cycles(ctx)
    for name in order:  # callees first: typing a def never recurses into another
        def_type(ctx, ctx.defs[name])
    for site in section_sites(ctx):
        check_site(ctx, site)
    each_body(ctx, lambda name, body: [check_site(ctx, site) for site in instruction_sites(name, body)])


def check_site(ctx: Context, site: Site) -> None:
    """Type one expression and compare with the type its place wants."""
    found = typeof(ctx, site.expr, site.scope)
    if found is not None and site.want is not None and found not in site.want:
        wanted = " or ".join(_ARTICLE[w] for w in site.want)
        code = "E032" if site.want == (BOOLEAN,) else "E033"
        hint = ("compare it, e.g. `dist(shepherd, goal) < 10`" if code == "E032" else
                "a vector has two numbers: take `norm(v)` or `dist(a, b)`" if found == VECTOR else
                "use it as a `when` condition instead" if found == BOOLEAN else "")
        ctx.report(error(code, f"{site.role} must be {wanted}, but this is {_ARTICLE[found]}", site.expr.span, hint))


def typeof(ctx: Context, expr, scope: Scope) -> str | None:
    """The type of expr in scope (None when a part of it is unknown or wrong; the problem is reported once)."""
    found = _RULES[type(expr)](ctx, expr, scope)
    if found is not None:
        ctx.types[id(expr)] = found
    return found


def _number(ctx, node, scope):
    return SCALAR


def _name(ctx, node: A.Name, scope: Scope):
    name = node.id
    if name in scope.params or name in CONSTANTS or (scope.sense and name == BIAS):
        return SCALAR
    if name in scope.lets:
        return ctx.types.get(id(scope.lets[name].value))
    if name in BY_NAME:  # before consts: a const taking a vocabulary name is an error of its own
        return vocabulary_kind(name)
    return SCALAR if name in ctx.consts else None  # None when unknown (names reported it)


def _unary(ctx, node: A.Unary, scope):
    t = typeof(ctx, node.operand, scope)
    if t == BOOLEAN:
        ctx.report(error("E030", "cannot negate a boolean with `-`", node.span, "use `not` for booleans"))
        return None
    return t


def _binary(ctx, node: A.Binary, scope):
    left, right = typeof(ctx, node.left, scope), typeof(ctx, node.right, scope)
    if left is None or right is None:
        return None
    op = node.op
    result = ARITHMETIC.get((op, left, right))
    if result is None:
        hint = {("*", VECTOR, VECTOR): "vectors do not multiply: use `dist(a, b)` or `norm(v)`",
                ("/", SCALAR, VECTOR): "divide a vector by a scalar, not the other way round"}.get(
            (op, left, right), "booleans only combine with and/or/not" if BOOLEAN in (left, right) else
            "both sides must be scalars, or vectors for + and -")
        ctx.report(error("E030", f"`{op}` cannot combine {_ARTICLE[left]} and {_ARTICLE[right]}", node.span, hint))
    return result


def _compare(ctx, node: A.Compare, scope):
    left, right = typeof(ctx, node.left, scope), typeof(ctx, node.right, scope)
    if left is None or right is None:
        return BOOLEAN
    ok = (left == right == SCALAR) or (node.op in ("==", "!=") and left == right == BOOLEAN)
    if not ok:
        hint = "compare distances, e.g. `dist(a, b) < 5`" if VECTOR in (left, right) else \
            "a boolean is already a condition: drop the comparison"
        ctx.report(error("E030", f"`{node.op}` cannot compare {_ARTICLE[left]} with {_ARTICLE[right]}",
                         node.span, hint))
    return BOOLEAN


def _logic(ctx, node: A.Logic, scope):
    for side in (node.left, node.right):
        t = typeof(ctx, side, scope)
        if t is not None and t != BOOLEAN:
            ctx.report(error("E030", f"`{node.op}` needs booleans on both sides, but this is {_ARTICLE[t]}",
                             side.span, "compare it first, e.g. `x > 0`"))
    return BOOLEAN


def _not(ctx, node: A.Not, scope):
    t = typeof(ctx, node.operand, scope)
    if t is not None and t != BOOLEAN:
        ctx.report(error("E030", f"`not` needs a boolean, but this is {_ARTICLE[t]}", node.operand.span,
                         "compare it first, e.g. `not (x > 0)`"))
    return BOOLEAN


def _vector(ctx, node: A.Vector, scope):
    ok = True
    for part in (node.x, node.y):
        t = typeof(ctx, part, scope)
        if t is not None and t != SCALAR:
            ctx.report(error("E030", f"a vector's parts must be scalars, but this is {_ARTICLE[t]}", part.span,
                             "write (x, y) with two numbers or scalar expressions; a vector's length is norm(v)"))
            ok = False
    return VECTOR if ok else None


def _call(ctx, node: A.Call, scope):
    func = node.func
    if func in ctx.defs and func not in FUNCTIONS:
        return _call_def(ctx, node, scope)
    fn = FUNCTIONS.get(func)
    if fn is None:
        return None  # unknown function: names reported it
    if func == "potential":
        return _potential(ctx, node, scope)
    if fn.variadic:
        if len(node.args) < 2:
            ctx.report(error("E031", f"`{func}` takes two or more scalars, got {len(node.args)}", node.span,
                             f"for example {func}(a, b)"))
        return SCALAR if _arguments(ctx, node, [SCALAR] * len(node.args), scope) else None
    if len(node.args) != len(fn.params):
        ctx.report(error("E031", f"`{func}` takes {_count(len(fn.params))}, got {len(node.args)}", node.span,
                         f"signature: {func}({', '.join(fn.params)})" if not fn.temporal else
                         f"for example {func}(dist(shepherd, gcm))"))
        for arg in node.args:
            typeof(ctx, arg, scope)
        return None
    if func == "heading":
        return _heading(ctx, node, scope)
    if fn.temporal:
        t = typeof(ctx, node.args[0], scope)
        if func == "change" and t == BOOLEAN:
            ctx.report(error("E037", "`change` needs a scalar or a vector, but this is a boolean",
                             node.args[0].span, "use `prev(x) != x` to test whether a boolean changed"))
            return None
        return t
    return fn.result if _arguments(ctx, node, list(fn.params), scope) else None


def _potential(ctx, node: A.Call, scope):
    """potential(x) or potential(x, gamma): two scalars, gamma optional. Every call is kept for the shaping
    pass, which checks where it stands (so it need not walk every expression again)."""
    ctx.potentials[id(node)] = node
    if len(node.args) not in (1, 2):
        ctx.report(error("E031", f"`potential` takes one or two arguments, got {len(node.args)}", node.span,
                         "potential(x), or potential(x, gamma) with gamma in (0, 1]: "
                         "for example potential(-dist(gcm, goal))"))
        for arg in node.args:
            typeof(ctx, arg, scope)
        return None
    return SCALAR if _arguments(ctx, node, [SCALAR] * len(node.args), scope) else None


def _count(n: int) -> str:
    return {1: "one argument", 2: "two arguments", 3: "three arguments"}.get(n, f"{n} arguments")


def _arguments(ctx, node: A.Call, wanted: list[str], scope) -> bool:
    ok = True
    for position, (arg, want) in enumerate(zip(node.args, wanted), 1):
        t = typeof(ctx, arg, scope)
        if t is None:
            ok = False
        elif t != want:
            ctx.report(error("E037", f"argument {position} of `{node.func}` must be {_ARTICLE[want]}, "
                                     f"but this is {_ARTICLE[t]}", arg.span, _argument_hint(node.func, t, want)))
            ok = False
    return ok


def _argument_hint(func: str, got: str, want: str) -> str:
    if want == SCALAR and got == VECTOR:
        return "take `norm(v)` for a vector's length" + ("; `bearing(a, b)` gives a direction" if func == "angle"
                                                        else "")
    if want == VECTOR and got == SCALAR:
        return "positions are vectors: shepherd, gcm, furthest, goal, collect_point, drive_point, or (x, y)"
    return ""


def _heading(ctx, node: A.Call, scope):
    arg = node.args[0]
    inner = arg.args[0] if isinstance(arg, A.Call) and arg.func == "prev" and len(arg.args) == 1 else arg
    q = BY_NAME.get(inner.id) if isinstance(inner, A.Name) else None
    if q is None or q.heading is None:
        entities = [q.name for q in BY_NAME.values() if q.heading]
        ctx.report(error("E039", "`heading` takes an entity that has a heading in the world", arg.span,
                         "entities with a heading: " + ", ".join(entities)
                         + "; for the direction from a to b use `bearing(a, b)`"))
        return None
    typeof(ctx, arg, scope)
    return SCALAR


def _call_def(ctx, node: A.Call, scope):
    d = ctx.defs[node.func]
    if len(node.args) != len(d.params):
        ctx.report(error("E031", f"`{d.name}` takes {_count(len(d.params))}, got {len(node.args)}", node.span,
                         f"it is declared as def {d.name}({', '.join(d.params)}) on line {d.span.line}"))
        for arg in node.args:
            typeof(ctx, arg, scope)
        return None
    ok = _arguments(ctx, node, [SCALAR] * len(d.params), scope)
    result = def_type(ctx, d)
    return result if ok else None


def def_type(ctx, d: A.Def) -> str | None:
    """The result type of a def (its parameters are scalars)."""
    key = id(d.body)
    if key in ctx.types:
        return ctx.types[key]
    if getattr(ctx, "_typing_defs", None) is None:
        ctx._typing_defs = set()
    if d.name in ctx._typing_defs:
        return None  # recursion: reported by _def_cycles
    ctx._typing_defs.add(d.name)
    try:
        scope = Scope(f"the def `{d.name}`", params=d.params, def_name=d.name)
        sink = Context(ctx.curriculum, consts=ctx.consts, defs=ctx.defs, types=ctx.types,  # errors: reported once
                       potentials=ctx.potentials)
        sink._typing_defs = ctx._typing_defs
        return typeof(sink, d.body, scope)
    finally:
        ctx._typing_defs.discard(d.name)


def _def_cycles(ctx: Context):
    order, cycles = dependency_order(def_calls(ctx.defs))
    for path in cycles:
        start = path[0]
        ctx.report(error("E034", f"def `{start}` calls itself ({cycle_text(path)})", ctx.defs[start].name_span,
                         "defs cannot be recursive: write the repeated step out, or use clip/min/max"))
    return order, cycles


_RULES = {A.Number: _number, A.Name: _name, A.Unary: _unary, A.Binary: _binary, A.Compare: _compare,
          A.Logic: _logic, A.Not: _not, A.Vector: _vector, A.Call: _call}
