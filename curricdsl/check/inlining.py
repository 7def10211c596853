"""Inlining: what lowering will build from each expression - its size and depth once defs are inlined, and
whether a `prev` ends up inside another `prev` (directly, through a let, or through a def).

The compiler (curricdsl.compiler.ir.Lowerer) substitutes a def's arguments into its body, and re-reads a
let's value on the previous frame under `prev`. An expression can so grow, and deepen, far past what it looks
like, and a `prev` can land inside another. This pass computes, without building anything, what lowering
would meet: for every def and frame a *form*, the size and depth of its body in terms of the sizes and
depths of its arguments, composed at each call. The limits below are the compiler's; an expression the
checker accepts never reaches them when it is lowered.
"""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.revisions import each_body
from curricdsl.check.scope import Lets, decision_expressions, def_calls, dependency_order, item_expressions
from curricdsl.diagnostics import error
from curricdsl.prelude import FUNCTIONS
from curricdsl.syntax import MAX_DEPTH
from curricdsl.syntax import ast as A

MAX_NODES = 200_000  # IR nodes lowering builds for one instruction, or for one sense, pass test or condition
CUR, PREV = "cur", "prev"
_CAP = MAX_NODES + 1  # sizes saturate here: anything larger is refused anyway


def _cap(n: int) -> int:
    return n if n < _CAP else _CAP


class Form:
    """What lowering one expression in one frame builds. With def parameters unknown, `size` and `depth` are
    the parts that do not come from arguments; `args[(i, frame)] = (count, levels)`: argument i is lowered
    `count` times in `frame`, `levels` below the top at most. `bad`: (node, why) where a `prev` would reach two
    steps back whatever the arguments are, else None. Forms are never changed once made."""

    __slots__ = ("size", "depth", "args", "bad")

    def __init__(self, size: int = 1, depth: int = 1, args: dict | None = None, bad: tuple | None = None):
        self.size, self.depth, self.args, self.bad = size, depth, args if args is not None else _NO_ARGS, bad


_NO_ARGS: dict = {}
LEAF = Form()  # a number, a name, a let on the current frame: one node


class _Scope:
    """Where an expression is lowered: the def whose parameters it may name, the lets before it."""

    def __init__(self, params: tuple[str, ...] = (), lets: Lets | None = None, position: int = 0):
        self.params = {p: i for i, p in enumerate(params)}
        self.lets, self.position = lets, position


class Inliner:
    """Forms of the expressions of one curriculum (its defs, computed once per def and frame)."""

    def __init__(self, ctx: Context):
        self.ctx = ctx
        self.defs: dict[tuple[str, str], Form] = {}  # (def, frame) -> the form of its body
        self.let_forms: dict[tuple[int, int], Form] = {}  # a let's value on the previous frame

    # ------------------------------------------------------------ defs, callees first

    def prepare(self) -> None:
        for name in _callees_first(self.ctx.defs):
            d = self.ctx.defs[name]
            for frame in (CUR, PREV):
                self.defs[(name, frame)] = self.form(d.body, frame, _Scope(d.params))

    # ------------------------------------------------------------ one expression

    def form(self, node, frame: str, scope: _Scope) -> Form:
        kind = type(node)
        if kind is A.Name:
            return self._name(node, frame, scope)
        if kind is A.Number:
            return LEAF
        if kind is A.Call:
            return self._call(node, frame, scope)
        return _combine([self.form(child, frame, scope) for child in _operands(node)])

    def _name(self, node: A.Name, frame: str, scope: _Scope) -> Form:
        index = scope.params.get(node.id)
        if index is not None:  # the argument, lowered where the parameter stands
            return Form(size=1, depth=1, args={(index, frame): (1, 1)})
        if frame == CUR or scope.lets is None:  # a let on the current frame is a local; the rest are leaves
            return LEAF
        found = scope.lets.visible(node.id, scope.position)
        if found is None:
            return LEAF
        inner = self._let_prev(found, scope.lets)
        bad = inner.bad and (node, f"`{node.id}` uses `prev` (its let, line {found[1].span.line}), so under "
                                   "`prev` it would reach two steps back")
        return Form(size=_cap(1 + inner.size), depth=1 + inner.depth, bad=bad)

    def _let_prev(self, found: tuple[int, A.Let], lets: Lets) -> Form:
        position, let = found
        key = (id(lets), id(let))  # a let kept by a revision sees that revision's lets before it
        form = self.let_forms.get(key)
        if form is None:
            form = self.let_forms[key] = self.form(let.value, PREV, _Scope(lets=lets, position=position))
        return form

    def _call(self, node: A.Call, frame: str, scope: _Scope) -> Form:
        func = node.func
        if (func, frame) in self.defs and func not in FUNCTIONS:
            return self._inline(node, frame, scope)
        if func in ("prev", "change", "potential") and node.args:
            if frame == PREV:
                return Form(bad=(node, f"`{func}` inside `prev` would reach two steps back: frames hold one step"))
            parts = [self.form(node.args[0], PREV, scope)]
            if func != "prev":  # change: x - prev(x); potential: gamma * x - prev(x)
                parts += [self.form(arg, CUR, scope) for arg in node.args]
            return _combine(parts)
        if func == "heading":
            arg = node.args[0] if node.args else None
            if frame == PREV and isinstance(arg, A.Call) and arg.func == "prev":
                return Form(bad=(arg, "`prev` inside `prev` would reach two steps back: frames hold one step"))
            return LEAF
        return _combine([self.form(arg, frame, scope) for arg in node.args])

    def _inline(self, node: A.Call, frame: str, scope: _Scope) -> Form:
        body = self.defs[(node.func, frame)]
        d = self.ctx.defs[node.func]
        size, depth, args = 1 + body.size, 1 + body.depth, {}
        bad = None
        if body.bad is not None:
            bad = (node, f"`{d.name}` uses `prev` (def, line {d.span.line}), so under `prev` it would reach two "
                         "steps back") if frame == PREV else (node, None)  # None: reported at the def itself
        for (i, where), (count, levels) in body.args.items():
            if i >= len(node.args):
                continue
            arg = self.form(node.args[i], where, scope)
            size += count * arg.size
            depth = max(depth, 1 + levels + arg.depth)
            for key, (c, lv) in arg.args.items():
                old_c, old_lv = args.get(key, (0, 0))
                args[key] = (_cap(old_c + count * c), max(old_lv, 1 + levels + lv))
            if bad is None and arg.bad is not None:
                bad = arg.bad if where == CUR or self.form(node.args[i], CUR, scope).bad else (
                    node.args[i], f"`{d.name}` reads its argument `{d.params[i]}` under `prev` (line {d.span.line}), "
                                  "and this argument uses `prev` itself: that would reach two steps back")
        return Form(size=_cap(size), depth=min(depth, MAX_DEPTH + 1), args=args, bad=bad)


def _operands(node):
    kind = type(node)
    if kind is A.Binary or kind is A.Compare or kind is A.Logic:
        return (node.left, node.right)
    if kind is A.Unary or kind is A.Not:
        return (node.operand,)
    if kind is A.Vector:
        return (node.x, node.y)
    return ()


def _combine(parts: list[Form]) -> Form:
    """The form of a node whose operands have these forms: one node more, one level deeper."""
    size, depth, args, bad = 1, 1, None, None
    for part in parts:
        size += part.size
        if part.depth >= depth:
            depth = part.depth + 1
        if part.args:
            args = {} if args is None else args
            for key, (count, levels) in part.args.items():
                old_c, old_lv = args.get(key, (0, 0))
                args[key] = (_cap(old_c + count), max(old_lv, 1 + levels))
        if bad is None:
            bad = part.bad
    return Form(size if size < _CAP else _CAP, depth if depth <= MAX_DEPTH else MAX_DEPTH + 1, args, bad)


def _callees_first(defs: dict[str, A.Def]) -> list[str]:
    """Def names, each after every def its body calls; defs on a cycle (E034) are left out."""
    return dependency_order(def_calls(defs))[0]


# ---------------------------------------------------------------- the pass


def inlining(ctx: Context) -> None:
    inliner = Inliner(ctx)
    inliner.prepare()
    for d in ctx.defs.values():  # a def's own prev inside prev; its size and depth count where it is used
        _nested_prev(ctx, inliner.form(d.body, CUR, _Scope(d.params)))
    each_body(ctx, lambda name, body: _instruction(ctx, inliner, name, body))
    for expr in top_expressions(ctx.curriculum):
        form = inliner.form(expr, CUR, _Scope())
        _report(ctx, expr, form)
        _too_large(ctx, expr, form.size, "this expression")


def _instruction(ctx: Context, inliner: Inliner, name: str, body) -> None:
    def visit(expr, form: Form, before: int, total: int) -> None:
        _report(ctx, expr, form)
        if before <= MAX_NODES < total:  # where the instruction crosses the limit, as lowering would
            _too_large(ctx, expr, total, f"instruction `{name}`")

    instruction_forms(inliner, body, visit)


def instruction_forms(inliner: Inliner, body, visit) -> None:
    """visit(expression, its form, the instruction's size before it, and after it) for the let values,
    amounts and conditions of an instruction body in order (lowering counts the whole instruction at once)."""
    lets, total = Lets(), 0
    for position, item in enumerate(body):
        scope = _Scope(lets=lets, position=position)
        for expr in item_expressions(item):
            form = inliner.form(expr, CUR, scope)
            before, total = total, _cap(total + form.size)
            visit(expr, form, before, total)
        if isinstance(item, A.Let):
            lets.bind(position, item)


def top_expressions(c: A.Curriculum):
    """The expressions lowered one at a time: senses, the frame, pass tests, selector, hold and switch conditions."""
    yield from c.entry.senses if c.entry else ()
    yield from c.entry.frames if c.entry else ()
    yield from decision_expressions(c)


def _nested_prev(ctx: Context, form: Form) -> None:
    if form.bad is not None and form.bad[1] is not None:
        node, why = form.bad
        ctx.report(error("E036", why, node.span, "take the difference over one step with one `prev`, "
                                                  "e.g. `x - prev(x)`; frames hold the current and the previous step"))


def _report(ctx: Context, expr, form: Form) -> None:
    _nested_prev(ctx, form)
    if form.depth > MAX_DEPTH:
        ctx.report(error("E012", f"this expression grows more than {MAX_DEPTH} deep when its defs are inlined",
                         expr.span, "split it with `let`: a let is computed once and read as a name"))


def _too_large(ctx: Context, expr, size: int, what: str) -> None:
    if size > MAX_NODES:
        ctx.report(error("E012", f"{what} grows past {MAX_NODES} nodes when its defs are inlined", expr.span,
                         "use `let` for repeated parts instead of nesting defs inside defs"))


def instruction_sizes(ctx: Context) -> dict[str, int]:
    """The IR nodes lowering builds for each instruction and revision body (what MAX_NODES bounds); for
    tests that hold the compiler's own count to it."""
    inliner = Inliner(ctx)
    inliner.prepare()
    sizes = {}
    for name, body in ctx.bodies.items():
        def visit(expr, form, before, total, name=name):
            sizes[name] = total
        sizes[name] = 0
        instruction_forms(inliner, body, visit)
    return sizes
