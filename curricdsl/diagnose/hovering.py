"""Hovering: episodes that run to the step limit close to the target without reaching it, when staying near
the goal pays more than finishing (REFERENCE §4: hovering beats finishing)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence, pooled
from curricdsl.diagnose.finding import Diagnosis, Finding

GAP = 1.0  # the last state is within twice the criterion's bounds (gap 0: passing)
SHARE = 0.25  # of the held-out episodes


def hovering_episodes(passed, steps, limit: int, gap) -> np.ndarray:
    """(E,) bool: not passed, at the step limit, and the last state within GAP of passing."""
    gap = np.asarray(gap, dtype=float)
    return ~np.asarray(passed, dtype=bool) & (np.asarray(steps) >= limit) & (np.nan_to_num(gap, nan=np.inf) <= GAP)


def hovering(row: RowEvidence) -> Finding | None:
    if not row.runs:
        return None
    gap = pooled(row, "gap")
    if not np.isfinite(gap).any():
        return None  # a criterion whose distance to passing cannot be measured (== or != tests)
    flags = np.concatenate([hovering_episodes(r.passed, r.steps, r.limit, r.gap) for r in row.runs])
    value = float(flags.mean())
    data = {"seeds": [r.seed for r in row.runs], "gap": [r.gap for r in row.runs],
            "timed_out": [~r.passed.astype(bool) & (r.steps >= r.limit) for r in row.runs]}
    evidence = tuple((f"seed {r.seed}", f"{int(hovering_episodes(r.passed, r.steps, r.limit, r.gap).sum())} of "
                      f"{len(r.steps)} episodes hover; median gap at the end {np.nanmedian(r.gap):.2f}")
                     for r in row.runs if np.isfinite(r.gap).any())
    limit = row.runs[0].limit
    if value < SHARE:
        return Finding("hovering", row.key, value, SHARE, False, f"{int(flags.sum())} of {len(flags)} held-out "
                       f"episodes ended at the step limit ({limit}) close to passing", evidence, data=data)
    text = (f"{int(flags.sum())} of {len(flags)} held-out episodes ran to the step limit ({limit}) within "
            f"{GAP + 1:g}x of the criterion's bounds (median gap {np.median(gap[flags]):.2f}): the learner hovers "
            "near the target instead of finishing")
    revision = ("make finishing pay more than hovering: a completion bonus for every step left (bonus * (T - t)) "
                "larger than the most any step pays, or a cost per step while the criterion is false")
    return Finding("hovering", row.key, value, SHARE, True, text, evidence, revision, data)


HOVERING = Diagnosis("hovering", "Hovering near the target",
                     "share of held-out episodes that end at the step limit, not passed, with the last state within "
                     f"{GAP + 1:g}x of the criterion's bounds (gap = how far past its bound each comparison of the "
                     "pass test is, relative to the bound: the largest for `and`, the smallest for `or`)",
                     f"at {SHARE:.0%} of the episodes or more", hovering)
