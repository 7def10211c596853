"""Expressions that see one frame: the senses, the learner's frame, the pass tests, the selector's conditions
and its holds. Their kernels are handed the current frame only (the observation is made, a pass is judged and
a skill is chosen from the state as it is), so a `prev` or `change` there - written, or inside a def it calls -
would silently read the current frame: prev(x) would be x and change(x) zero. The rewards and the switched
concurrent reward's conditions see two frames and may use them.
"""

from __future__ import annotations

from curricdsl.check.context import Context
from curricdsl.check.scope import state_conditions, walk_expr
from curricdsl.diagnostics import error
from curricdsl.syntax import ast as A

TWO_FRAMES = ("prev", "change")


def one_frame(ctx: Context) -> None:
    reading = _defs_reading_the_step_before(ctx.defs)
    for expr, where in _one_frame_expressions(ctx.curriculum):
        for node in walk_expr(expr):
            if not isinstance(node, A.Call):
                continue
            if node.func in TWO_FRAMES:
                why = f"`{node.func}` in {where}, which sees only the current frame"
            elif node.func in reading:
                why = f"`{node.func}` reads `{reading[node.func]}` in {where}, which sees only the current frame"
            else:
                continue
            ctx.report(error("E083", why, node.func_span,
                             "senses, pass tests and the selector read the state as it is: write it without "
                             "`prev`, and reward a change in an instruction, whose rules see the step before"))
            break  # one report per expression


def _one_frame_expressions(c: A.Curriculum):
    if c.entry is not None:
        yield from ((e, "a sensed quantity") for e in c.entry.senses)
        yield from ((e, "the learner's frame") for e in c.entry.frames)
    yield from state_conditions(c)


def _defs_reading_the_step_before(defs: dict[str, A.Def]) -> dict[str, str]:
    """def -> `prev` or `change`, for every def whose body reads the step before, itself or through a def."""
    direct = {}
    calls: dict[str, set[str]] = {}
    for name, d in defs.items():
        calls[name] = set()
        for node in walk_expr(d.body):
            if isinstance(node, A.Call):
                if node.func in TWO_FRAMES and name not in direct:
                    direct[name] = node.func
                elif node.func in defs:
                    calls[name].add(node.func)
    reading, changed = dict(direct), True
    while changed:  # a fixed point: cycles among defs are refused elsewhere and only stop growth here
        changed = False
        for name, callees in calls.items():
            if name not in reading:
                for callee in callees:
                    if callee in reading:
                        reading[name] = reading[callee]
                        changed = True
                        break
    return reading
