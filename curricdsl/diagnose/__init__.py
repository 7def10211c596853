"""Formative diagnosis (Dick and Carey's step 8): named checks that say what went wrong with an instruction and
why, each with its threshold, its evidence and the revision it suggests, run over every row in DIAGNOSES order.

    findings = diagnose(rows)        # rows: RowEvidence (curricdsl.evaluate.evidence gathers them)
"""

from __future__ import annotations

from curricdsl.diagnose.diversity import DIVERSITY
from curricdsl.diagnose.dominant_rule import DOMINANT_RULE
from curricdsl.diagnose.evidence import RowEvidence
from curricdsl.diagnose.farming import FARMING
from curricdsl.diagnose.finding import Diagnosis, Finding
from curricdsl.diagnose.hand_over import HAND_OVER
from curricdsl.diagnose.hovering import HOVERING
from curricdsl.diagnose.memorised import MEMORISED
from curricdsl.diagnose.over_fitting import OVER_FITTING
from curricdsl.diagnose.standing_still import STANDING_STILL

# The order the report shows them in: what the learner does first, then how it was taught.
DIAGNOSES: tuple[Diagnosis, ...] = (FARMING, STANDING_STILL, HOVERING, DOMINANT_RULE, HAND_OVER, DIVERSITY,
                                    OVER_FITTING, MEMORISED)
BY_NAME = {d.name: d for d in DIAGNOSES}


def diagnose(rows: list[RowEvidence], diagnoses: tuple[Diagnosis, ...] = DIAGNOSES) -> list[Finding]:
    """Every diagnosis on every row it applies to, diagnosis by diagnosis, rows in their order."""
    return [f for d in diagnoses for row in rows if (f := d.check(row)) is not None]


__all__ = ["BY_NAME", "DIAGNOSES", "Diagnosis", "Finding", "RowEvidence", "diagnose"]
