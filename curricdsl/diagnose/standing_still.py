"""Standing still: a learner that hardly moves or never engages the flock, the safest policy when moving
costs more than it earns (REFERENCE §4: the standing-still trap)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence, positive_share
from curricdsl.diagnose.finding import Diagnosis, Finding

TRAVEL = 0.1  # of what full speed covers in the episode: below it, the shepherd hardly moves
ENGAGED = 0.01  # of the steps exerting force on some sheep: below it, the shepherd never engages
SHARE = 0.25  # of the runs standing still


def still(travel: np.ndarray, engaged: np.ndarray, passed: np.ndarray) -> np.ndarray:
    """(E,) bool: episodes not passed in which the shepherd hardly moved or never engaged (a shepherd that
    passes without moving far has done its job)."""
    return ((np.asarray(travel) < TRAVEL) | (np.asarray(engaged) < ENGAGED)) & ~np.asarray(passed, dtype=bool)


def stands_still(travel: np.ndarray, engaged: np.ndarray, passed: np.ndarray) -> bool:
    """A run stands still when more than half of its held-out episodes are still."""
    return bool(np.mean(still(travel, engaged, passed)) > 0.5) if len(travel) else False


def still_span(generations: np.ndarray, travel: np.ndarray) -> tuple[int, int] | None:
    """The longest run of consecutive recorded generations whose best network hardly moved, as (first, last)."""
    best, start = None, None
    for k, moving in enumerate(np.asarray(travel) >= TRAVEL):
        if not moving and start is None:
            start = k
        if start is not None and (moving or k == len(travel) - 1):
            end = k - 1 if moving else k
            if best is None or end - start > best[1] - best[0]:
                best = (start, end)
            start = None
    return None if best is None else (int(generations[best[0]]), int(generations[best[1]]))


def standing_still(row: RowEvidence) -> Finding | None:
    if row.kind == "expert" or not row.runs:
        return None
    flags = [stands_still(r.travel, r.engaged, r.passed) for r in row.runs]
    value = float(np.mean(flags))
    data = {"seeds": [r.seed for r in row.runs], "travel": [r.travel for r in row.runs],
            "engaged": [r.engaged for r in row.runs]}
    evidence = tuple((f"seed {r.seed}", f"travel {np.median(r.travel):.0%} of full speed, force on "
                      f"{np.median(r.engaged):.1%} of steps (medians over episodes)"
                      + (": stands still" if f else "")) for r, f in zip(row.runs, flags))
    if value < SHARE:
        return Finding("standing_still", row.key, value, SHARE, False, f"{sum(flags)} of {len(flags)} runs stand "
                       "still or never engage", evidence, data=data)
    idle = [r for r, f in zip(row.runs, flags) if f]
    text = (f"{len(idle)} of {len(flags)} runs stand still or never engage: median travel "
            f"{np.median(np.concatenate([r.travel for r in idle])):.0%} of full speed, force on "
            f"{np.median(np.concatenate([r.engaged for r in idle])):.1%} of steps")
    span = _recorded_span(idle)
    if span:
        when = f"in generation {span[1]}" if span[1] == span[2] else f"from generation {span[1]} to {span[2]}"
        text += f"; in seed {span[0]} the best network stood still {when}"
    payers = _payers(row, idle)
    if payers:
        text += "; its reward came from " + ", ".join(f"`{name}` ({share:.0%})" for name, share in payers)
    revision = ("make standing still cost: pay progress (a change of distance) rather than rules that pay a "
                "shepherd that stays put" + (f" ({', '.join(f'`{n}`' for n, _ in payers)})" if payers else "")
                + ", add a cost per step while the criterion is false, or start training closer to the flock")
    return Finding("standing_still", row.key, value, SHARE, True, text, evidence, revision, data)


def _recorded_span(runs) -> tuple[int, int, int] | None:
    for run in runs:
        if run.recorded is not None:
            span = still_span(run.recorded.generations, run.recorded.travel)
            if span is not None:
                return (run.seed, *span)
    return None


def _payers(row: RowEvidence, runs) -> list[tuple[str, float]]:
    """The rules that earned most in the still episodes: the two largest shares, when they earned anything."""
    if not row.rules:
        return []
    totals = [r.rule_total[still(r.travel, r.engaged, r.passed)] for r in runs]
    share = positive_share(np.concatenate(totals)) if totals else np.zeros(len(row.rules))
    order = [int(k) for k in np.argsort(-share)[:2] if share[k] > 0]
    return [(row.rules[k], float(share[k])) for k in order]


STANDING_STILL = Diagnosis("standing_still", "Standing still",
                           f"share of runs whose network, in most held-out episodes, fails while it travels under "
                           f"{TRAVEL:.0%} of what full speed covers or exerts force on a sheep on under "
                           f"{ENGAGED:.0%} of the steps",
                           f"at {SHARE:.0%} of the runs or more", standing_still)
