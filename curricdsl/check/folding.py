"""Folding: the values known before a run, computed as the compiler folds them (curricdsl.prelude's reference
implementations: IEEE, never raising), and reported where they stop being finite numbers.

A value is known before the run when it is made of numbers, `pi`, consts and built-ins of them, defs called on
such values, and, where a value must be fixed before the run (a const, a start, a step count), the world's
parameters. The compiler folds exactly these parts of every expression into constants, so a literal beyond
the float range, `1e308 * 10` or `log(0)` anywhere would become an infinite reward: each is refused (E062)
at the node where the value stops being finite.
"""

from __future__ import annotations

import math

from curricdsl import prelude
from curricdsl.check.context import Context
from curricdsl.diagnostics import error
from curricdsl.prelude import BOOLEAN, CONSTANTS, FUNCTIONS, SCALAR, VECTOR
from curricdsl.syntax import ast as A
from sim.settings import WorldSettings
from sim.vocabulary import BY_NAME

MAX_STEPS = 400_000  # operations one site may take to fold (defs inlined); beyond, it counts as not known


class NotStatic(Exception):
    """The expression has no value before a run (already reported, or a run-time name)."""


def finite(value) -> bool:
    if isinstance(value, tuple):
        return math.isfinite(value[0]) and math.isfinite(value[1])
    return isinstance(value, bool) or math.isfinite(value)


def shown(value) -> str:
    """A value for a message, exactly: whole numbers in full, others as the shortest text that reads back as
    the same float (`1.0000001`, not `1`: a rounded value could contradict the rule it breaks)."""
    if isinstance(value, tuple):
        return f"({shown(value[0])}, {shown(value[1])})"
    if isinstance(value, bool):
        return "true" if value else "false"
    value = float(value)
    return str(int(value)) if math.isfinite(value) and value == int(value) and abs(value) < 1e15 else repr(value)


def operand(value) -> str:
    """A value as an operand in a message: a negative one in brackets, `(-8) ** 0.5`, as the printer
    writes it (`-8 ** 0.333333` would read as -(8 ** 0.333333))."""
    text = shown(value)
    return f"({text})" if text.startswith("-") else text


class Folder:
    """Folds the expressions of one curriculum. `world`: the world's parameters count as known (a const, a
    start); in a rule they are read from the frame. `consts`: the const values to use (default ctx.static)."""

    def __init__(self, ctx: Context, world: bool, consts: dict[str, float] | None = None, report: bool = True):
        self.ctx, self.world, self.report = ctx, world, report
        self.consts = ctx.static if consts is None else consts
        self.steps = 0
        self.memo: dict[tuple, object] = {}
        self.runtime: tuple[A.Call, str, str] | None = None  # (a def call, the def, the quantity its body reads)
        self.read: str | None = None  # the last quantity of the frame met

    def site(self, expr, lets=()) -> object | None:
        """The value of a whole expression (None: not known before the run), reporting E062 where a value stops
        being finite. `lets`: names of lets visible there (run-time values)."""
        self.steps, self.runtime, self.read = 0, None, None
        try:
            return self._value(expr, None, lets, True)
        except (RecursionError, _TooLong):
            return None

    # ------------------------------------------------------------ one node

    def _value(self, node, params, lets, at_site: bool):
        kind = type(node)
        if kind is A.Number:
            if at_site and not math.isfinite(node.value):
                self._problem(node, "this number is too large for a float (the largest is about 1.8e308)")
            return node.value
        if kind is A.Name:
            return self._name(node, params, lets)
        self.steps += 1
        if self.steps > MAX_STEPS:
            raise _TooLong
        if kind is A.Call:
            return self._call(node, params, lets, at_site)
        parts = [self._value(child, params, lets, at_site) for child in _operands(node)]
        if any(p is None for p in parts):
            return None
        value = _apply(node, parts)
        if value is None:
            return None
        if at_site and not finite(value) and all(finite(p) for p in parts):
            self._problem(node, f"`{_text(node, parts)}` is {shown(value)}")
        return value

    def _name(self, node: A.Name, params, lets):
        name = node.id
        if params is not None and name in params:
            return params[name]
        if name in lets:
            return None
        if name in self.ctx.consts:
            return self.consts.get(name)
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name == prelude.BIAS:
            return 1.0
        world = self.ctx.world
        if self.world and world is not None and (name == "f_N" or name in WorldSettings.model_fields):
            return float(world.f_N if name == "f_N" else getattr(world, name))
        if name in BY_NAME:
            self.read = name  # a quantity of the frame: known only during the run
        return None

    def _call(self, node: A.Call, params, lets, at_site: bool):
        func = node.func
        args = [self._value(arg, params, lets, at_site) for arg in node.args]
        if func in self.ctx.defs and func not in FUNCTIONS:
            value = self._inline(node, args, at_site)
        elif func == "prev":
            value = args[0] if len(args) == 1 else None
        elif func == "change":  # x - prev(x), both known: the same value
            value = None if len(args) != 1 or _type(args[0]) not in (SCALAR, VECTOR) else \
                prelude.arith("-", args[0], args[0], _type(args[0]), _type(args[0]))
        elif func == "potential":  # gamma * x - prev(x) as the compiler lowers it (x - prev(x) for gamma 1)
            value = potential_value(args)
        elif func in FUNCTIONS and None not in args and _takes(FUNCTIONS[func], args):
            value = prelude.call(func, args)
        else:
            return None
        if value is not None and at_site and not finite(value) and all(a is None or finite(a) for a in args):
            self._problem(node, f"`{func}({', '.join('...' if a is None else shown(a) for a in args)})` is "
                                f"{shown(value)}")
        return value

    def _inline(self, node: A.Call, args: list, at_site: bool):
        d = self.ctx.defs[node.func]
        if len(args) != len(d.params) or any(_type(a) != SCALAR for a in args if a is not None):
            return None  # a def's parameters are scalars (else a type error, reported)
        key = (d.name, *args)
        if key not in self.memo:  # (its value, the quantity of the run its body reads, if any)
            outer, self.read = self.read, None
            self.memo[key] = (self._value(d.body, dict(zip(d.params, args)), (), False), self.read)
            self.read = outer
        value, read = self.memo[key]
        self.read = self.read or read  # what the def reads, its caller reads
        if at_site and value is None and self.runtime is None and read and not any(a is None for a in args):
            self.runtime = (node, d.name, read)
        return value

    def _problem(self, node, what: str) -> None:
        if self.report:
            self.ctx.report(error("E062", f"{what}: a value computed before the run must be a finite number",
                                  node.span, "check for an overflow, a division by zero or the logarithm of zero"))


def potential_value(args: list):
    """The value of potential(x[, gamma]) when x and gamma are known numbers, else None."""
    if len(args) not in (1, 2) or any(not isinstance(a, float) for a in args):
        return None
    x, gamma = args[0], (args[1] if len(args) == 2 else prelude.POTENTIAL_GAMMA)
    return prelude.arith("-", x if gamma == 1.0 else prelude.arith("*", gamma, x), x)


class _TooLong(Exception):
    pass


def _operands(node):
    if isinstance(node, (A.Binary, A.Compare, A.Logic)):
        return (node.left, node.right)
    if isinstance(node, (A.Unary, A.Not)):
        return (node.operand,)
    if isinstance(node, A.Vector):
        return (node.x, node.y)
    return ()


def _type(value) -> str | None:
    """The type of a folded value (None: not a value of the language, e.g. a vector of vectors)."""
    if isinstance(value, tuple):
        return VECTOR if all(_type(part) == SCALAR for part in value) else None
    return BOOLEAN if isinstance(value, bool) else SCALAR if isinstance(value, (int, float)) else None


def _takes(fn, args) -> bool:
    """Whether a built-in with a reference implementation takes these values (else: a type error, reported)."""
    if fn.reference is None or not args:
        return False
    wanted = [SCALAR] * len(args) if fn.variadic else fn.params
    return len(args) == len(wanted) and all(_type(a) == w for a, w in zip(args, wanted))


def _apply(node, parts):
    """The value of an operation on folded operands, or None when the operands are not of the types it takes
    (the types pass reports that, as for `norm(((1, 2), 3))`: folding it would compute nonsense or raise)."""
    types = tuple(_type(p) for p in parts)
    if isinstance(node, A.Binary):
        if (node.op, *types) not in prelude.ARITHMETIC:
            return None
        return prelude.arith(node.op, parts[0], parts[1], *types)
    if isinstance(node, A.Unary):
        return prelude.negate(parts[0], types[0]) if types[0] in (SCALAR, VECTOR) else None
    if isinstance(node, A.Compare):
        ok = types == (SCALAR, SCALAR) or (node.op in ("==", "!=") and types == (BOOLEAN, BOOLEAN))
        return prelude.compare(node.op, parts[0], parts[1]) if ok else None
    if isinstance(node, A.Logic):
        return prelude.logic(node.op, parts[0], parts[1]) if types == (BOOLEAN, BOOLEAN) else None
    if isinstance(node, A.Not):
        return (not parts[0]) if types[0] == BOOLEAN else None
    if isinstance(node, A.Vector):
        return (parts[0], parts[1]) if types == (SCALAR, SCALAR) else None
    return None


def _text(node, parts) -> str:
    if isinstance(node, A.Binary):
        return f"{operand(parts[0])} {node.op} {operand(parts[1])}"
    return operand(parts[0])


def static_value(ctx: Context, expr) -> float:
    """The value of an expression that must be known before the run (the checker has accepted it); raises
    NotStatic when it is not."""
    value = Folder(ctx, world=True, report=False).site(expr)
    if value is None or isinstance(value, (tuple, bool)):
        raise NotStatic
    return float(value)
