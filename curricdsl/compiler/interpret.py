"""The reference semantics: a plain-Python evaluator of the IR, with the same IEEE rules as the kernels.

Values: a scalar is a Python float, a vector a (x, y) tuple of floats, a boolean a bool. Each operation is
curricdsl.prelude's reference implementation (ir.apply), which the kernels' helpers mirror operation for
operation: division by zero gives +-inf (0/0 gives nan), sqrt and log of negatives give nan, log(0) gives
-inf, exp and ** overflow to inf, cos/sin of inf give nan; min and max propagate nan.

Named conventions (the kernels implement the same):
- angle(a, b): the smallest absolute difference of two headings, in [0, pi].
- bearing(a, b): the heading from a to b, in [0, 2 pi) (0 when a = b).
- dist, norm, unit: by hypot, so no square overflows (finite up to about 1e308).
- unit(v): v / |v|, and the zero vector for the zero vector (as the world does).
- a boolean world quantity (`force`) is true when its frame slot is > 0.5.
"""

from __future__ import annotations

from curricdsl import prelude
from curricdsl.compiler import ir

# the reference implementations, under the names the tests and docs use
div, power, sqrt, log, exp, cos, sin = (prelude.div, prelude.power, prelude.sqrt, prelude.log, prelude.exp,
                                        prelude.cos, prelude.sin)
fmin, fmax, norm, dist, unit, angle, bearing = (prelude.fmin, prelude.fmax, prelude.norm, prelude.dist,
                                                prelude.unit, prelude.angle, prelude.bearing)


def evaluate(node: ir.Node, prev, cur, local: dict | None = None):
    """The value of an IR node on the frames prev and cur (arrays indexed by vocabulary slot).

    `local` holds the values of the instruction's lets by (name, version). Single-frame uses pass prev = cur.
    """
    if isinstance(node, (ir.Const, ir.Bool)):
        return node.value
    if isinstance(node, ir.Read):
        frame = cur if node.frame == ir.CUR else prev
        s = node.slot
        if node.type == ir.VECTOR:
            return (float(frame[s]), float(frame[s + 1]))
        if node.type == ir.BOOLEAN:
            return bool(frame[s] > 0.5)
        return float(frame[s])
    if isinstance(node, ir.Local):
        return local[(node.name, node.version)]
    if not isinstance(node, ir.Node):
        raise TypeError(f"the interpreter has no rule for {type(node).__name__}")
    return ir.apply(node, [evaluate(child, prev, cur, local) for child in node.children])


def rule_values(instruction: ir.InstructionIR, prev, cur) -> list[float]:
    """Each rule's contribution to the reward of one step (the per-rule kernel's reference).

    A `once` branch applies only while its memory slot of `prev` is 0, and when it applies it sets the slot
    in `cur` to 1 (the rollout carries the memory from each frame to the next before the reward)."""
    if cur[ir.read("t", ir.CUR).slot] <= 0.0:
        prev = cur  # at t = 0, prev(x) is x
    local, out = {}, []
    for item in instruction.items:
        if isinstance(item, ir.LetIR):
            local[(item.name, item.version)] = evaluate(item.value, prev, cur, local)
            continue
        value = 0.0
        for branch in item.branches:
            if branch.once is not None and prev[branch.once] != 0.0:
                continue  # paid earlier in the episode: as if its condition failed
            if branch.when is None or evaluate(branch.when, prev, cur, local):
                amount = evaluate(branch.amount, prev, cur, local)
                value = amount if branch.sign > 0 else -amount
                if branch.once is not None:
                    cur[branch.once] = 1.0
                break
        out.append(value)
    return out


def reward(instruction: ir.InstructionIR, prev, cur) -> float:
    """The reward of one step: the sum of the rules' contributions, in rule order."""
    total = 0.0
    for value in rule_values(instruction, prev, cur):
        total += value
    return total
