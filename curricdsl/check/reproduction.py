"""Reproduction: a `reproduces` line names rows the evaluation will have, each with a rate between 0 and 1."""

from __future__ import annotations

from decimal import Decimal

from curricdsl.check.context import Context
from curricdsl.check.folding import shown
from curricdsl.diagnostics import did_you_mean, error


def rows(ctx: Context) -> list[str]:
    """The names a paper's rate may take: the formative plan's lines (an instruction's name, or the line's
    `as NAME`) and the summative's variants."""
    c = ctx.curriculum
    names = [t.line_name for t in c.formative.trains] if c.formative else []
    s = c.summative
    if s is not None:
        names += [kind for kind, present in (("hierarchy", s.hierarchy), ("concurrent", s.concurrent),
                                             ("baseline", s.baseline), ("expert", s.expert)) if present is not None]
    return names


def _rows_hint(known: list[str]) -> str:
    what = ("name a line of the formative plan (its instruction, or its `as NAME`), or hierarchy, concurrent, "
            "baseline or expert of the summative")
    if known:
        return f"{what}; rows here: {', '.join(known)}"
    return (f"this curriculum has no rows yet (no formative line, no summative): write the rows the paper's rates "
            f"are for first, or drop the rates (`reproduces \"...\"` alone); a rate may {what}")


def reproduction(ctx: Context) -> None:
    goal = ctx.curriculum.goal
    if goal is None or goal.reproduces is None:
        return
    known, seen = rows(ctx), {}
    for rate in goal.reproduces.rates:
        if rate.row not in known:
            ctx.report(error("E080", f"the paper's rate names `{rate.row}`, which is no row of this evaluation",
                             rate.row_span, did_you_mean(rate.row, known) or "", _rows_hint(known)))
        elif rate.row in seen:
            ctx.report(error("E080", f"the paper's rate of `{rate.row}` is given twice", rate.row_span,
                             "keep one", related=(("given first here", seen[rate.row]),)))
        seen.setdefault(rate.row, rate.row_span)
        if not 0.0 <= rate.rate <= 1.0:
            ctx.report(error("E081", f"the paper's rate of `{rate.row}` is {shown(rate.rate)}: a success rate is from 0 "
                             "to 1", rate.span, f"write a share: {rate.row} = {shown(float(Decimal(repr(rate.rate)) / 100))} for "
                             f"{shown(rate.rate)}%" if 1 < rate.rate <= 100 else "write a share from 0 to 1"))
