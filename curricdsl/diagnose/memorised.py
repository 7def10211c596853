"""Learnt the training starts, not the assessment: the final best network passes far more of its few training
episodes than of the held-out ones. A stage ended by `until` is the sharpest case (it stops the moment the
training starts are passed), but any row trained on a few fixed starts can show it."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import RowEvidence
from curricdsl.diagnose.finding import Diagnosis, Finding

GAP = 0.25  # training pass rate minus held-out pass rate of the final best network, mean over runs


def memorised(row: RowEvidence) -> Finding | None:
    runs = [r for r in row.runs if r.history and r.history[-1].get("best_train_pass_rate") is not None]
    if not row.trained or not runs:
        return None
    train = np.array([float(r.history[-1]["best_train_pass_rate"]) for r in runs])
    held = np.array([float(np.mean(r.passed)) for r in runs])
    gaps = train - held
    value = float(np.mean(gaps))
    worst = int(np.argmax(gaps))
    evidence = tuple((f"seed {r.seed}", f"training {t:.2f}, held out {h:.2f} after {len(r.history)} generations")
                     for r, t, h in zip(runs, train, held))
    text = (f"the final best network passed {np.mean(train):.2f} of its training episodes and {np.mean(held):.2f} "
            f"of the held-out ones (mean over {len(runs)} runs; seed {runs[worst].seed}: {train[worst]:.2f} against "
            f"{held[worst]:.2f} after {len(runs[worst].history)} generations)")
    data = {"seeds": [r.seed for r in runs], "train": train, "held_out": held}
    if value < GAP:
        return Finding("memorised", row.key, value, GAP, False, text, evidence, data=data)
    return Finding("memorised", row.key, value, GAP, True, text + ": it learnt its training starts, not its "
                   "assessment", evidence, "train on more starts (`episodes`), draw fresh ones every generation "
                   "(`resample fresh`), or raise or drop a stage's `until`, which ends it once those few starts pass",
                   data)


MEMORISED = Diagnosis("memorised", "Learnt the training starts, not the assessment",
                      "the final best network's pass rate on its training episodes minus that on the held-out "
                      "episodes (mean over runs)", f"at {GAP:g} or more", memorised, share=False)
