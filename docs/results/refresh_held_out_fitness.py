"""One-off repair of docs/results, kept for the record: the summative job wrote its held-out episodes of the
concurrent and baseline networks (scored with no reward) over the episodes.npz of their own runs (scored with
their reward), so those held fitness 0. The summative job now writes summative_episodes.npz beside them. This
recomputes the runs' own episodes with the code now, checks that everything but the fitness is unchanged (the
same trajectories, steps and passes: the summative assessment is their training assessment), and rewrites them.

    python docs/results/refresh_held_out_fitness.py docs/results
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from curricdsl.evaluate import plan
from curricdsl.evaluate import replay
from curricdsl.evaluate.runs import compiled_for
from curricdsl.learn.runstore import RunStore


def main(out: Path) -> int:
    compiled = compiled_for(str(out / "curriculum.curric"))
    for row in (r for r in plan.rows(compiled) if r.kind in ("concurrent", "baseline")):
        prob = replay.problem(compiled, row)
        for run in sorted((out / row.key).glob("seed-*"), key=lambda p: int(p.name[5:])):
            store = RunStore(run)
            old = store.read_npz("episodes.npz")
            if np.any(old["fitness"] != 0):
                continue  # recorded with the run's reward already
            seed = int(run.name[5:])
            best = store.read_npz("best_networks.npz")["final"]
            new = replay.episodes_npz(replay.held_out(prob, best, seed, None))
            same = [k for k in old if k != "fitness" and not np.array_equal(old[k], new[k])]
            if same:
                print(f"{run}: differs in {same}; left alone", file=sys.stderr)
                return 1
            store.write_npz("episodes.npz", new)
            print(f"{run}: held-out fitness recomputed (mean {np.mean(new['fitness']):.1f}), all else the same")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
