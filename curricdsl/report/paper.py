"""The paper a curriculum says it reproduces (its goal's `reproduces` line), and the paper's rate of each row."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Paper:
    title: str  # as the curriculum gives it, e.g. "Clayton and Abbass, IEEE CEC 2019, Table 1"
    rates: dict[str, float]  # row name (an instruction, or a summative variant) -> the paper's success rate

    def rate(self, row) -> float | None:
        """The paper's rate of a report row (formative rows by instruction, summative rows by variant)."""
        name = row.instruction if row.kind == "formative" else row.kind
        return self.rates.get(name)


def paper_of(source: str | None) -> Paper | None:
    """The stored curriculum's `reproduces` line, or None (no line, or a curriculum that no longer parses)."""
    if source is None:
        return None
    from curricdsl.syntax import CurricSyntaxError, parse

    try:
        goal = parse(source, "curriculum.curric").goal
    except CurricSyntaxError:
        return None
    if goal is None or goal.reproduces is None:
        return None
    return Paper(goal.reproduces.paper, {r.row: r.rate for r in goal.reproduces.rates})
