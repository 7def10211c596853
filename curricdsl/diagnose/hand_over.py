"""A composition failing at the hand-over: the states in which the selector hands the shepherd to the next
skill lie outside the starts that skill was trained from (Konidaris and Barto 2009: a skill's initiation set
must cover the termination set of the skill before it)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence, Starts
from curricdsl.diagnose.finding import Diagnosis, Finding

COVERAGE = 0.5  # of the hand-over states inside the range of the next skill's training starts


def covered(distance: np.ndarray, angle: np.ndarray, starts: Starts) -> np.ndarray:
    """(H,) bool: hand-over states within the training starts' range of distance and of angle."""
    distance, angle = np.asarray(distance, dtype=float), np.asarray(angle, dtype=float)
    if len(starts.distance) == 0:
        return np.zeros(len(distance), dtype=bool)
    return ((distance >= starts.distance.min()) & (distance <= starts.distance.max())
            & (angle >= starts.angle.min()) & (angle <= starts.angle.max()))


def hand_over(row: RowEvidence) -> Finding | None:
    runs = [r for r in row.runs if r.hand_over is not None]
    if row.kind != "hierarchy" or not runs or row.starts is None:
        return None
    handed = np.concatenate([r.hand_over.handed for r in runs]).astype(bool)
    distance = np.concatenate([r.hand_over.distance for r in runs])[handed]
    angle = np.concatenate([r.hand_over.angle for r in runs])[handed]
    passed = np.concatenate([r.passed for r in runs]).astype(bool)
    starts, skill = row.starts, row.starts.skill
    inside = covered(distance, angle, starts)
    value = float(inside.mean()) if len(inside) else 0.0
    data = {"relative": [r.hand_over.relative[r.hand_over.handed.astype(bool)] for r in runs],
            "passed": [r.passed[r.hand_over.handed.astype(bool)] for r in runs], "starts": starts.relative,
            "skill": skill}
    trained = (f"{starts.distance.min():.0f}-{starts.distance.max():.0f} from the GCM, "
               f"{starts.angle.min():.0f}-{starts.angle.max():.0f} degrees")
    evidence = (("episodes handed over", f"{int(handed.sum())} of {len(handed)}; passed "
                 f"{int(passed[handed].sum())} of them"),
                (f"{skill}'s training starts", trained))
    evidence += tuple((f"seed {r.seed}", _seed_line(r)) for r in runs)
    if not handed.any():
        return Finding("hand_over", row.key, 0.0, COVERAGE, True, f"the first skill never handed over to {skill} "
                       f"in {len(handed)} held-out episodes", evidence, "train the first skill until it finishes "
                       "from the summative starts (its assessment's starts should be the summative's)", data)
    text = (f"at the hand-over to {skill} the shepherd stood {np.median(distance):.0f} from the GCM and "
            f"{np.median(angle):.0f} degrees from behind the flock (medians), against {trained} in {skill}'s "
            f"training starts: {value:.0%} of the hand-overs lie within them")
    if value >= COVERAGE:
        return Finding("hand_over", row.key, value, COVERAGE, False, text, evidence, data=data)
    revision = (f"train {skill} from where the hand-over leaves it: starts all around the flock at "
                f"{np.percentile(distance, 10):.0f}-{np.percentile(distance, 90):.0f} units (a shepherd start "
                "in a disc about the flock), or starts taken from the hand-over states")
    return Finding("hand_over", row.key, value, COVERAGE, True, text, evidence, revision, data)


def _seed_line(run) -> str:
    h = run.hand_over
    handed = h.handed.astype(bool)
    if not handed.any():
        return f"no hand-over in {len(handed)} episodes"
    return (f"handed over in {int(handed.sum())} of {len(handed)}, passed {int(run.passed.sum())}; "
            f"{np.median(h.distance[handed]):.0f} from the GCM, {np.median(h.angle[handed]):.0f} degrees from behind")


HAND_OVER = Diagnosis("hand_over", "The hand-over between skills",
                      "share of the hand-over states (the shepherd's distance from the GCM and its angle from "
                      "straight behind the flock, when the selector first switches skill) inside the range of the "
                      "next skill's training starts",
                      f"below {COVERAGE:.0%}, or when no episode hands over", hand_over)
