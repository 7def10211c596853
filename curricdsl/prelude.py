"""The language's built-ins, defined once: types, operators, functions, constants and reserved names.

Each built-in function has one row in FUNCTIONS: its name, its signature, its reference implementation and the
helper a kernel calls. The checker types calls and computes the values known before a run with it, the
compiler lowers and folds with it, the interpreter evaluates the IR with it, and the emitter prints the
kernel's call from it. The reference implementations are the meaning of every operation; the kernels' helpers
(curricdsl.compiler.emit.HELPERS) perform the same IEEE 754 operations in the same order, so both give the
same bits. Nothing raises: division by zero gives +-inf (0/0 nan), sqrt and log of negatives nan, log(0)
-inf, exp and ** overflow to inf, cos and sin of inf nan; min, max and clip propagate nan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

SCALAR, VECTOR, BOOLEAN = "scalar", "vector", "boolean"
TYPES = (SCALAR, VECTOR, BOOLEAN)
TWO_PI = 2.0 * math.pi

CONSTANTS = {"pi": math.pi}
BIAS = "bias"  # the constant input 1 of the entry's `sense` line
MAX_NAME = 80  # characters of a name: every name may become part of a Python identifier in the kernels


# ---------------------------------------------------------------- scalar operations (IEEE, never raising)


def div(a: float, b: float) -> float:
    if b == 0.0:
        if a == 0.0 or a != a:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def _odd(b: float) -> bool:
    return math.isfinite(b) and b == int(b) and int(b) % 2 == 1


def power(a: float, b: float) -> float:
    """C's pow: IEEE results where Python's math.pow raises."""
    try:
        return math.pow(a, b)
    except OverflowError:
        return -math.inf if (a < 0 and _odd(b)) else math.inf
    except ValueError:
        if a == 0.0:  # zero to a negative power
            return math.copysign(math.inf, a) if _odd(b) else math.inf
        return math.nan


def _guard(fn, x: float) -> float:
    try:
        return fn(x)
    except OverflowError:
        return math.inf
    except ValueError:
        return math.nan


def sqrt(x: float) -> float:
    return math.sqrt(x) if x >= 0.0 or x != x else math.nan


def log(x: float) -> float:
    if x == 0.0:
        return -math.inf
    return math.log(x) if x > 0.0 or x != x else math.nan


def exp(x: float) -> float:
    return _guard(math.exp, x)


def cos(x: float) -> float:
    return _guard(math.cos, x)


def sin(x: float) -> float:
    return _guard(math.sin, x)


def fmin(a: float, b: float) -> float:
    return a if (a < b or a != a) else b


def fmax(a: float, b: float) -> float:
    return a if (a > b or a != a) else b


def clip(x: float, lo: float, hi: float) -> float:
    return fmin(fmax(x, lo), hi)


def hypot(x: float, y: float) -> float:
    """sqrt(x^2 + y^2) without overflow or underflow in the squares: the root of the sum where it lies
    between 1e-290 and 1e290 (every distance of a world: a root, two products and a sum, the cost of a step),
    else the larger magnitude times sqrt(1 + r^2), r = smaller / larger (within about an ulp throughout)."""
    q = x * x + y * y
    if 1e-290 < q < 1e290:
        return math.sqrt(q)
    ax, ay = abs(x), abs(y)
    if ax == math.inf or ay == math.inf:
        return math.inf
    if ax != ax or ay != ay:
        return math.nan
    big, small = (ax, ay) if ax >= ay else (ay, ax)
    if big == 0.0:
        return 0.0
    r = small / big
    return big * math.sqrt(1.0 + r * r)


# ---------------------------------------------------------------- vector operations


def norm(v) -> float:
    return hypot(v[0], v[1])


def dist(a, b) -> float:
    return hypot(a[0] - b[0], a[1] - b[1])


def unit(v):
    """v / |v|, and the zero vector for the zero vector (as the world does)."""
    n = hypot(v[0], v[1])
    if n == 0.0:
        return (0.0, 0.0)
    return (div(v[0], n), div(v[1], n))


def angle(a: float, b: float) -> float:
    """The smallest absolute difference of two headings, in [0, pi]."""
    d = abs(a - b)
    if not d < TWO_PI:  # the % is the identity below 2 pi, where headings and bearings differ: skip its fmod
        d = d % TWO_PI
    return fmin(d, TWO_PI - d)


def bearing(a, b) -> float:
    """The heading from a to b, in [0, 2 pi): atan2(dy, dx) moved up by 2 pi when negative; 0 when a = b
    (signed zeros included), and 0 where a tiny negative angle would round up to 2 pi."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    if dx == 0.0 and dy == 0.0:
        return 0.0
    theta = math.atan2(dy, dx)
    if theta < 0.0:
        theta += TWO_PI
        if theta >= TWO_PI:
            theta = 0.0
    return theta + 0.0  # -0.0 (dy = -0.0, dx > 0) becomes 0.0


# ---------------------------------------------------------------- the built-in functions

ANY, NUMBER, ENTITY = "any", "number", "entity"  # prev takes any type, change a scalar or a vector,
# heading an entity of the world that has a heading; each gives back the type of its argument or a scalar


@dataclass(frozen=True)
class Function:
    """A built-in function. `params` None: two or more scalars (min, max). `reference` None: a form the compiler
    resolves while lowering (prev, change, heading). `kernel`: what the generated code calls."""

    name: str
    params: tuple[str, ...] | None
    result: str
    reference: Callable | None
    kernel: str | None
    meaning: str

    @property
    def variadic(self) -> bool:
        return self.params is None

    @property
    def temporal(self) -> bool:
        return self.name in ("prev", "change")


FUNCTIONS: dict[str, Function] = {f.name: f for f in (
    Function("dist", (VECTOR, VECTOR), SCALAR, dist, "_dist", "distance between two positions"),
    Function("norm", (VECTOR,), SCALAR, norm, "_norm", "a vector's length"),
    Function("unit", (VECTOR,), VECTOR, unit, "_unit", "the vector scaled to length 1 ((0, 0) stays (0, 0))"),
    Function("angle", (SCALAR, SCALAR), SCALAR, angle, "_angle",
             "smallest absolute difference of two angles, in [0, pi]"),
    Function("bearing", (VECTOR, VECTOR), SCALAR, bearing, "_bearing",
             "the angle of b - a, in [0, 2 pi) (0 when a = b)"),
    Function("heading", (ENTITY,), SCALAR, None, None, "the heading of an entity"),
    Function("abs", (SCALAR,), SCALAR, abs, "abs", "absolute value"),
    Function("clip", (SCALAR, SCALAR, SCALAR), SCALAR, clip, "_clip", "x held inside [lo, hi]"),
    Function("sqrt", (SCALAR,), SCALAR, sqrt, "math.sqrt", "square root"),
    Function("exp", (SCALAR,), SCALAR, exp, "math.exp", "exponential"),
    Function("log", (SCALAR,), SCALAR, log, "math.log", "natural logarithm"),
    Function("cos", (SCALAR,), SCALAR, cos, "math.cos", "cosine"),
    Function("sin", (SCALAR,), SCALAR, sin, "math.sin", "sine"),
    Function("atan2", (SCALAR, SCALAR), SCALAR, math.atan2, "math.atan2", "atan2(y, x), in [-pi, pi]"),
    Function("min", None, SCALAR, fmin, "_fmin", "the smallest of two or more scalars"),
    Function("max", None, SCALAR, fmax, "_fmax", "the largest of two or more scalars"),
    Function("prev", (ANY,), ANY, None, None, "x on the previous step's frame"),
    Function("change", (NUMBER,), NUMBER, None, None, "x - prev(x)"),
    # potential(x) or potential(x, gamma): the whole amount of a rule without `when` (curricdsl.check.shaping)
    Function("potential", (SCALAR, SCALAR), SCALAR, None, None,
             "potential-based shaping: gamma * x - prev(x), gamma in (0, 1] known before the run (default 1)"),
)}
POTENTIAL_GAMMA = 1.0  # the discount of `potential(x)` without one: the shaping telescopes to x(last) - x(first)

# Names no const, def, def parameter or let may take: they always mean the built-in. (Consts and defs may not
# take a name of the world's vocabulary either; see curricdsl.check.symbols.)
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS) | {BIAS, "and", "or", "not"}
RESERVED_INSTRUCTIONS = frozenset({"concurrent"})  # its kernel would clash with the summative's reward_concurrent
# The rows of the summative, by name: no formative line may take one (a row's name, as a `reproduces` line gives
# it, must mean one row; curricdsl.check.symbols).
SUMMATIVE_ROWS = ("hierarchy", "concurrent", "baseline", "expert")


# ---------------------------------------------------------------- operators

ARITHMETIC: dict[tuple[str, str, str], str] = {  # (op, left type, right type) -> result type
    ("+", SCALAR, SCALAR): SCALAR, ("-", SCALAR, SCALAR): SCALAR, ("*", SCALAR, SCALAR): SCALAR,
    ("/", SCALAR, SCALAR): SCALAR, ("**", SCALAR, SCALAR): SCALAR,
    ("+", VECTOR, VECTOR): VECTOR, ("-", VECTOR, VECTOR): VECTOR,
    ("*", SCALAR, VECTOR): VECTOR, ("*", VECTOR, SCALAR): VECTOR, ("/", VECTOR, SCALAR): VECTOR,
}

_SCALAR_OPS = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": div, "**": power}
_COMPARE = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
            ">=": lambda a, b: a >= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b}


def arith(op: str, a, b, left: str = SCALAR, right: str = SCALAR):
    """The value of `a op b` for operands of the given types (a row of ARITHMETIC)."""
    if left == right == SCALAR:
        return _SCALAR_OPS[op](a, b)
    if op == "+":
        return (a[0] + b[0], a[1] + b[1])
    if op == "-":
        return (a[0] - b[0], a[1] - b[1])
    if op == "*":
        s, v = (a, b) if left == SCALAR else (b, a)
        return (v[0] * s, v[1] * s)
    return (div(a[0], b), div(a[1], b))  # vector / scalar


def negate(x, type_: str = SCALAR):
    return (-x[0], -x[1]) if type_ == VECTOR else -x


def compare(op: str, a, b) -> bool:
    return _COMPARE[op](a, b)


def logic(op: str, a: bool, b: bool) -> bool:
    return (a and b) if op == "and" else (a or b)


def call(name: str, args):
    """The value of a built-in on plain values (min and max of any number of arguments, left to right)."""
    fn = FUNCTIONS[name]
    if fn.variadic:
        out = args[0]
        for arg in args[1:]:
            out = fn.reference(out, arg)
        return out
    return fn.reference(*args)
