"""Lost diversity: the survivors of the evolution turned to clones, or their self-adapted rates collapsed, so
the search stopped exploring (REFERENCE §4)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence
from curricdsl.diagnose.finding import Diagnosis, Finding

CLONES = 0.5  # distinct survivors below this share of the survivors: mostly clones
SHARE = 0.5  # of the last quarter of the generations
LAST = 0.25  # the part of the run looked at: its last quarter


def lost(history: list[dict], mutation_min: float, crossover_max: float) -> tuple[float, float]:
    """(share of clone generations, share of collapsed-rate generations) over the last quarter of a run."""
    rows = [h for h in history if "survivors" in h]
    rows = rows[int(len(rows) * (1 - LAST)):] if rows else []
    if not rows:
        return 0.0, 0.0
    clones = np.mean([h["distinct_survivors"] < CLONES * max(h["survivors"], 1) for h in rows])
    rates = np.mean([h.get("mutation_mean", 1.0) < mutation_min or h.get("crossover_mean", 0.0) > crossover_max
                     for h in rows])
    return float(clones), float(rates)


def diversity(row: RowEvidence) -> Finding | None:
    runs = [r for r in row.runs if r.history]
    if not row.trained or not runs:
        return None
    figures = [lost(r.history, *row.diversity_limits) for r in runs]
    per_run = [max(c, m) for c, m in figures]
    value = float(np.mean(per_run))
    data = {"seeds": [r.seed for r in runs], "history": [r.history for r in runs], "limits": row.diversity_limits}
    evidence = tuple((f"seed {r.seed}", f"clones in {c:.0%}, collapsed rates in {m:.0%} of the last quarter's "
                      "generations") for r, (c, m) in zip(runs, figures))
    clones, rates = np.mean([c for c, _ in figures]), np.mean([m for _, m in figures])
    text = (f"in the last quarter of the generations the survivors were mostly clones in {clones:.0%} and their "
            f"rates had collapsed in {rates:.0%} of them (mean over {len(runs)} runs)")
    if value < SHARE:
        return Finding("diversity", row.key, value, SHARE, False, text, evidence, data=data)
    return Finding("diversity", row.key, value, SHARE, True, text + ": the search stopped exploring", evidence,
                   "switch the diversity guards on (`diversity both` in the strategy), or raise the population", data)


DIVERSITY = Diagnosis("diversity", "Survivors turned to clones, or collapsed rates",
                      f"share of the last quarter of the generations in which fewer than {CLONES:.0%} of the "
                      "survivors were distinct, or the survivors' mean rates had collapsed (the PDE's own limits: "
                      "mutation below mutation_min, crossover above crossover_max), the larger of the two, mean over "
                      "runs", f"at {SHARE:.0%} or more", diversity)
