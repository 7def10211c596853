"""What a diagnosis is and what it finds: a named check with its threshold, and its verdict on one row."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable


@dataclass(frozen=True)
class Finding:
    """The verdict of one diagnosis on one row of the evaluation, with its evidence."""

    name: str  # the diagnosis
    row: str  # the row's key
    value: float  # what was measured
    threshold: float  # where the diagnosis fires
    fault: bool  # the value is past the threshold: the instruction has this weakness
    finding: str  # one line: what was found
    evidence: tuple[tuple[str, str], ...] = ()  # (what, figure) lines
    revision: str = ""  # the revision it suggests, when at fault
    data: dict = field(default_factory=dict, compare=False)  # arrays for its figure

    @property
    def verdict(self) -> str:
        return "fault" if self.fault else "ok"

    def as_json(self) -> dict:
        """The entry of summary.json's `diagnoses`."""
        return {"name": self.name, "row": self.row, "value": _plain(self.value), "threshold": self.threshold,
                "verdict": self.verdict, "finding": self.finding}


@dataclass(frozen=True)
class Diagnosis:
    """A named check of an instruction's weakness (Dick and Carey's step 8), run on every row it applies to."""

    name: str
    title: str
    measures: str  # what the value is
    fires: str  # the threshold, in words
    check: Callable  # (RowEvidence) -> Finding | None (None: it does not apply to the row)
    share: bool = True  # the value is a share (shown as a percentage); else a plain number

    def show(self, value: float) -> str:
        if value != value:
            return "-"
        return f"{100 * value:.0f}%" if self.share else f"{value:.2f}"


def _plain(value: float):
    value = float(value)
    return None if value != value else value
