"""Over-fitting to the fixed training starts: the training fitness rises while the held-out pass rate falls
(every generation is scored on the same few starts, REFERENCE §4)."""

from __future__ import annotations

import numpy as np

from curricdsl.diagnose.evidence import Recorded, RowEvidence
from curricdsl.diagnose.finding import Diagnosis, Finding

DROP = 0.2  # of the held-out pass rate, from its best recorded generation to the last


def drop(recorded: Recorded) -> tuple[float, int]:
    """(fall of the held-out pass rate from its peak to the last recorded generation while the training fitness
    rose, 0 if it did not rise; the peak's generation)."""
    held, fitness = np.asarray(recorded.held_out_pass_rate), np.asarray(recorded.train_fitness)
    if len(held) < 2:
        return 0.0, int(recorded.generations[-1]) if len(held) else 0
    peak = int(np.argmax(held))
    fell = float(held[peak] - held[-1]) if fitness[-1] > fitness[peak] else 0.0
    return fell, int(recorded.generations[peak])


def over_fitting(row: RowEvidence) -> Finding | None:
    runs = [r for r in row.runs if r.recorded is not None and len(r.recorded.generations)]
    if not row.trained or not runs:
        return None
    drops = [drop(r.recorded) for r in runs]
    value = float(np.mean([d for d, _ in drops]))
    data = {"seeds": [r.seed for r in runs], "recorded": [r.recorded for r in runs]}
    evidence = tuple((f"seed {r.seed}", "held-out pass rate by recorded generation " + ", ".join(
        f"{int(g)}: {h:.2f}" for g, h in zip(r.recorded.generations, r.recorded.held_out_pass_rate))
        + f"; training pass rate at the last {r.recorded.train_pass_rate[-1]:.2f}") for r in runs)
    worst = int(np.argmax([d for d, _ in drops]))
    w, peak = runs[worst].recorded, drops[worst][1]
    text = (f"the held-out pass rate fell by {value:.2f} from its best recorded generation to the last while the "
            f"training fitness rose (mean over {len(runs)} runs; seed {runs[worst].seed}: from "
            f"{w.held_out_pass_rate.max():.2f} at generation {peak} to {w.held_out_pass_rate[-1]:.2f})")
    if value == 0:
        text = "the held-out pass rate of the recorded generations did not fall while the training fitness rose"
    if value < DROP:
        return Finding("over_fitting", row.key, value, DROP, False, text, evidence, data=data)
    return Finding("over_fitting", row.key, value, DROP, True, text + ": the networks fit the fixed training "
                   "starts", evidence, "score each network on more training starts (`episodes`), draw fresh starts "
                   "every generation (`resample fresh`), or stop where the held-out pass rate peaks", data)


OVER_FITTING = Diagnosis("over_fitting", "Over-fitting to the training starts",
                         "fall of the held-out pass rate of the recorded generations' best networks, from its best "
                         "generation to the last, where the training fitness rose in between (mean over runs)",
                         f"at {DROP:g} or more", over_fitting, share=False)
