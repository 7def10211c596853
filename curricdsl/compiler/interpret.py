"""The reference semantics: a plain-Python evaluator of the IR, with the same IEEE rules as the kernels.

Values: a scalar is a Python float, a vector a (x, y) tuple of floats, a boolean a bool. Every operation
follows IEEE 754 as numba's `error_model="numpy"` does: division by zero gives +-inf (0/0 gives nan), sqrt
and log of negatives give nan, log(0) gives -inf, exp and ** overflow to inf, cos/sin of inf give nan. min
and max propagate nan. The generated kernels define the same helpers (curricdsl.compiler.emit.PRELUDE).

Named conventions (the kernels implement the same):
- angle(a, b): the smallest absolute difference of two headings, in [0, pi].
- bearing(a, b): the heading from a to b, atan2(dy, dx) mod 2 pi, in [0, 2 pi) (0 when a = b).
- unit(v): v / |v|, and the zero vector for the zero vector (as the world does).
- a boolean world quantity (`force`) is true when its frame slot is > 0.5.
"""

from __future__ import annotations

import math

from curricdsl.compiler import ir

TWO_PI = 2.0 * math.pi


def div(a: float, b: float) -> float:
    if b == 0.0:
        if a == 0.0 or a != a:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def power(a: float, b: float) -> float:
    """C's pow: IEEE results where Python's math.pow raises."""
    try:
        return math.pow(a, b)
    except OverflowError:
        odd = b == int(b) and int(b) % 2 == 1
        return -math.inf if (a < 0 and odd) else math.inf
    except ValueError:
        if a == 0.0:  # zero to a negative power
            odd = b == int(b) and int(b) % 2 == 1
            return math.copysign(math.inf, a) if odd else math.inf
        return math.nan


def _guard(fn, *args) -> float:
    try:
        return fn(*args)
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


def norm(v) -> float:
    return sqrt(v[0] * v[0] + v[1] * v[1])


def unit(v):
    n = norm(v)
    if n == 0.0:
        return (0.0, 0.0)
    return (div(v[0], n), div(v[1], n))


def angle(a: float, b: float) -> float:
    d = abs(a - b) % TWO_PI
    return fmin(d, TWO_PI - d)


def bearing(a, b) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0]) % TWO_PI


FUNCTIONS = {
    "dist": lambda a, b: norm((a[0] - b[0], a[1] - b[1])),
    "norm": norm, "unit": unit, "angle": angle, "bearing": bearing, "abs": abs,
    "clip": lambda x, lo, hi: fmin(fmax(x, lo), hi),
    "sqrt": sqrt, "exp": exp, "log": log, "cos": cos, "sin": sin, "atan2": math.atan2,
    "min": fmin, "max": fmax,
}

_SCALAR_OPS = {"+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b, "/": div,
               "**": power}
_COMPARE = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b,
            ">=": lambda a, b: a >= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b}


def evaluate(node: ir.Node, prev, cur, local: dict | None = None):
    """The value of an IR node on the frames prev and cur (arrays indexed by vocabulary slot).

    `local` holds the values of the instruction's lets by (name, version). Single-frame uses pass prev = cur.
    """
    kind = type(node).__name__
    if kind == "Const":
        return node.value
    if kind == "Bool":
        return node.value
    if kind == "Read":
        frame = cur if node.frame == ir.CUR else prev
        s = node.slot
        if node.type == ir.VECTOR:
            return (float(frame[s]), float(frame[s + 1]))
        if node.type == ir.BOOLEAN:
            return bool(frame[s] > 0.5)
        return float(frame[s])
    if kind == "Local":
        return local[(node.name, node.version)]
    if kind == "Pack":
        return (evaluate(node.x, prev, cur, local), evaluate(node.y, prev, cur, local))
    if kind == "Neg":
        x = evaluate(node.x, prev, cur, local)
        return (-x[0], -x[1]) if node.type == ir.VECTOR else -x
    if kind == "Arith":
        return _arith(node, evaluate(node.a, prev, cur, local), evaluate(node.b, prev, cur, local))
    if kind == "Cmp":
        return _COMPARE[node.op](evaluate(node.a, prev, cur, local), evaluate(node.b, prev, cur, local))
    if kind == "Logic":
        a, b = evaluate(node.a, prev, cur, local), evaluate(node.b, prev, cur, local)
        return (a and b) if node.op == "and" else (a or b)
    if kind == "Not":
        return not evaluate(node.x, prev, cur, local)
    if kind == "Call":
        return FUNCTIONS[node.func](*(evaluate(a, prev, cur, local) for a in node.args))
    raise TypeError(f"the interpreter has no rule for {kind}")


def _arith(node: ir.Arith, a, b):
    op, ta, tb = node.op, node.a.type, node.b.type
    if ta == tb == ir.SCALAR:
        return _SCALAR_OPS[op](a, b)
    if op == "+":
        return (a[0] + b[0], a[1] + b[1])
    if op == "-":
        return (a[0] - b[0], a[1] - b[1])
    if op == "*":
        s, v = (a, b) if ta == ir.SCALAR else (b, a)
        return (v[0] * s, v[1] * s)
    return (div(a[0], b), div(a[1], b))  # vector / scalar


def rule_values(instruction: ir.InstructionIR, prev, cur) -> list[float]:
    """Each rule's contribution to the reward of one step (the per-rule kernel's reference)."""
    if cur[ir.read("t", ir.CUR).slot] <= 0.0:
        prev = cur  # at t = 0, prev(x) is x
    local, out = {}, []
    for item in instruction.items:
        if isinstance(item, ir.LetIR):
            local[(item.name, item.version)] = evaluate(item.value, prev, cur, local)
            continue
        value = 0.0
        for branch in item.branches:
            if branch.when is None or evaluate(branch.when, prev, cur, local):
                amount = evaluate(branch.amount, prev, cur, local)
                value = amount if branch.sign > 0 else -amount
                break
        out.append(value)
    return out


def reward(instruction: ir.InstructionIR, prev, cur) -> float:
    """The reward of one step: the sum of the rules' contributions, in rule order."""
    total = 0.0
    for value in rule_values(instruction, prev, cur):
        total += value
    return total
