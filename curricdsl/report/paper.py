"""The paper a curriculum says it reproduces (its goal's `reproduces` line), and the paper's rate of each row."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Paper:
    title: str  # as the curriculum gives it, e.g. "Clayton and Abbass, IEEE CEC 2019, Table 1"
    rates: dict[str, float]  # row name (a formative line's, or a summative variant's) -> the paper's success rate

    def rate(self, row) -> float | None:
        """The paper's rate of a report row, matched by the row's name, its key without `formative/` or
        `summative/`: a formative line's `as NAME` (else its instruction's), or a summative variant's on the
        first summative assessment. So a rate stands beside one row: not beside the other lines of its
        instruction (the stages of a chain, on other assessments), nor beside the variant on the further
        assessments (`concurrent@far_env`), which the paper did not run."""
        return self.rates.get(row.key.partition("/")[2])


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
