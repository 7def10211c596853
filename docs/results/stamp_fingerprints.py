"""Give the runs of an evaluation directory made before runs carried fingerprints the fingerprint of the code
now, so that `curricc evaluate --reuse` can use them, but only after checking that the code now makes them:
some runs are retrained from nothing in a temporary directory and must come out bit for bit the same.

    python docs/results/stamp_fingerprints.py docs/results [--check formative/collect:1 formative/drive:2 ...]

Exit 0 when every checked run was reproduced and the others were stamped, 1 when a checked run differed
(then nothing is stamped).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from curricdsl.evaluate import plan
from curricdsl.evaluate.executor import run_all
from curricdsl.evaluate.presets import PRESETS
from curricdsl.evaluate.runs import compiled_for, job_fingerprint
from curricdsl.learn.runstore import RunStore

COMPARED = ("best_networks.npz", "front.npz", "episodes.npz")


def jobs_of(out: Path) -> list[plan.Job]:
    """The training jobs `curricc evaluate` planned for this directory, one per run store it holds."""
    meta = json.loads((out / "evaluation.json").read_text())
    path = out / "curriculum.curric"
    compiled = compiled_for(str(path))
    preset = PRESETS[meta["preset"]["name"]]
    seed0 = int(compiled.strategy.get("seed", 0))
    seeds = sorted({int(d.name[5:]) for d in out.glob("*/*/seed-*") if d.is_dir()})
    _, train, _ = plan.jobs(compiled, path, out, list(range(seed0, max(seeds) + 1)), preset.train_overrides(),
                            preset.held_out)
    return [j for j in train if (out / j.row.key / f"seed-{j.seed}" / "run.json").exists()]


def same_run(a: Path, b: Path) -> list[str]:
    """The arrays that differ between two run stores (empty: the same run)."""
    differ = []
    for name in COMPARED:
        x, y = RunStore(a).read_npz(name), RunStore(b).read_npz(name)
        differ += [f"{name}:{k}" for k in sorted(set(x) | set(y))
                   if k not in x or k not in y or not np.array_equal(x[k], y[k])]
    return differ


def main() -> int:
    args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    args.add_argument("out", type=Path)
    args.add_argument("--check", nargs="+", default=["formative/collect:1", "formative/drive:2"],
                      help="ROW:SEED runs to retrain and compare before stamping")
    args.add_argument("--workers", type=int, default=2)
    a = args.parse_args()
    jobs = jobs_of(a.out)
    compiled = compiled_for(str(a.out / "curriculum.curric"))
    wanted = {(k.rsplit(":", 1)[0], int(k.rsplit(":", 1)[1])) for k in a.check}
    with tempfile.TemporaryDirectory() as tmp:
        checks = [replace(j, out=tmp) for j in jobs if (j.row.key, j.seed) in wanted]
        if len(checks) != len(wanted):
            print(f"not every --check run is in {a.out}: {sorted(wanted)}", file=sys.stderr)
            return 1
        run_all(checks, a.workers, "retraining to check")
        for j in checks:
            differ = same_run(a.out / j.row.key / f"seed-{j.seed}", Path(tmp) / j.row.key / f"seed-{j.seed}")
            if differ:
                print(f"{j.name}: retrained, differs in {', '.join(differ)}; nothing stamped", file=sys.stderr)
                return 1
            print(f"{j.name}: retrained from nothing, the same bit for bit ({', '.join(COMPARED)})")
    stamped = 0
    for j in jobs:
        store = RunStore(a.out / j.row.key / f"seed-{j.seed}")
        info = store.read_json("run.json")
        if info.get("status") == "finished" and "held_out" in info and not info.get("fingerprint"):
            store.write_json("run.json", info | {"fingerprint": job_fingerprint(compiled, j)})
            stamped += 1
    print(f"stamped {stamped} of {len(jobs)} runs in {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
