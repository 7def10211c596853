"""Shaping: `potential(x)` or `potential(x, gamma)` is potential-based shaping (Ng, Harada and Russell 1999),
gamma * x - prev(x), only as the whole amount of a rule without `when` or `once`: paid at every step, its sum
over an episode telescopes (gamma 1: x at the end minus x at the start), so it cannot be farmed. Gated by a
condition, paid once, scaled, or read anywhere else (a let, a def, a guard, a sense), it is shaping of another
form, which can be. gamma is a number known before the run, in (0, 1]."""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.folding import Folder, shown
from curricdsl.check.scope import CONSTANTS, STATIC_WORLD, walk_expr
from curricdsl.diagnostics import error
from curricdsl.syntax import ast as A
from sim.vocabulary import BY_NAME

EXAMPLE = "shape: award potential(-dist(gcm, goal))"


def shaping(ctx: Context) -> None:
    if not ctx.potentials:  # the types pass keeps every call it met: most curricula have none
        return
    allowed = set()
    for items in _written_bodies(ctx.curriculum):
        lets = {item.name for item in items if isinstance(item, A.Let)}
        for item in items:
            whole = _whole_amount(item)
            if whole is not None:
                allowed.add(id(whole))
                _gamma(ctx, whole, lets)
    inner = {id(n) for call in ctx.potentials.values() for arg in call.args for n in walk_expr(arg)
             if isinstance(n, A.Call) and n.func == "potential" and id(call) not in allowed}
    for call in sorted(ctx.potentials.values(), key=lambda c: (c.span.line, c.span.column)):
        if id(call) not in allowed and id(call) not in inner:  # a nested one is told once, at the outermost
            ctx.report(error("E079", "`potential` must be the whole amount of a rule without `when` or `once`",
                             call.func_span, "shaping paid only on some steps, once, scaled, or read inside "
                                             "another expression is not potential-based and can be farmed: write "
                                             f"a rule of its own, `{EXAMPLE}` (scale inside: potential(2 * x))"))


def _written_bodies(c: A.Curriculum):
    """Every rule and let as written, once: the instructions' bodies and the revisions' own edits."""
    for ins in c.instructions:
        yield ins.body
    for rev in c.revisions:
        yield tuple(e.item for e in rev.edits if not isinstance(e, A.Remove))


def _whole_amount(item) -> A.Call | None:
    """The potential call that is the whole amount of an unconditional, repeated rule, if the item is one."""
    if isinstance(item, A.Rule) and item.when is None and not item.once and isinstance(item.amount, A.Call) \
            and item.amount.func == "potential":
        return item.amount
    return None


def _gamma(ctx: Context, call: A.Call, lets: set[str]) -> None:
    if len(call.args) != 2:
        return
    gamma = call.args[1]
    for node in walk_expr(gamma):
        if isinstance(node, A.Name) and node.id not in ctx.consts and node.id not in CONSTANTS and (
                node.id in lets or (node.id in BY_NAME and node.id not in STATIC_WORLD)):
            ctx.report(error("E038", f"`{node.id}` changes during a run, but the discount of `potential` must be "
                                     "known before it", node.span,
                             "write a number in (0, 1], or a const: potential(x, 0.99)"))
            return
    value = Folder(ctx, world=True, report=False).site(gamma)
    if isinstance(value, float) and not 0.0 < value <= 1.0:
        ctx.report(error("E060", f"the discount of `potential` is {shown(value)}: it must be in (0, 1]", gamma.span,
                         "gamma 1 (the default) makes the shaping telescope to x(last) - x(first)"))
