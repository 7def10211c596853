"""The per-seed figures docs/results/README.md quotes, from the run stores alone: the held-out episodes are
replayed from each run's networks and seeds (curricdsl.evaluate.replay), so nothing recomputable need be kept.

- each chain: the held-out pass rate of every stage on its own assessment, and the hand-over starts found;
- the hierarchy, on each summative assessment: where the shepherd stands when the selector first picks the
  driver (a distance from the GCM, and an angle from straight behind the flock: 0 degrees is on the line from
  the goal through the GCM, beyond the flock), how often the selector switches per episode, and what passed;
- concurrent: collections per held-out summative episode (the flock becoming collected) and where the GCM ends.

    python docs/results/analysis.py docs/results
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from curricdsl.evaluate.replay import Replay
from sim.vocabulary import S_FN, S_FURTHEST_DIST, S_GCM

HOLD = 1.5  # the shipped hierarchy holds driving while furthest_dist <= 1.5 f_N (its `hold` line)


def stages(root: Path, seeds: list[int]) -> None:
    summary = json.loads((root / "summary.json").read_text())
    rows = {r["key"]: r for r in summary["rows"]}
    print("stages: held-out pass rate on the stage's own assessment, seeds " + " ".join(map(str, seeds)))
    for key, row in rows.items():
        if row["kind"] == "formative" and (row.get("after") or any(r.get("after") == key for r in rows.values())):
            rates = {r["seed"]: r["pass_rate"] for r in row["pass_rates"]}
            cells = " ".join(f"{rates[s]:.2f}" if s in rates else "-" for s in seeds)
            print(f"  {key:28s} {cells}")
    for key, row in rows.items():
        for s in seeds:
            run = root / key / f"seed-{s}" / "run.json"
            found = json.loads(run.read_text()).get("hand_over") if run.exists() else None
            if found:
                t, h = found["training"], found["held_out"]
                print(f"  {key} seed {s}: hand-overs found {t['found']}/{t['asked']} for training "
                      f"({t['tried']} tried), {h['found']}/{h['asked']} held out ({h['tried']} tried)")


def _choices(frames: np.ndarray, steps: int) -> np.ndarray:
    """The selector's choice at each step (1 = driving), with its hold."""
    fd, fn = frames[: steps + 1, S_FURTHEST_DIST], frames[0, S_FN]
    out, last = np.zeros(steps + 1, dtype=np.int8), 0
    for t in range(steps + 1):
        last = 1 if fd[t] <= fn or (last == 1 and fd[t] <= HOLD * fn) else 0
        out[t] = last
    return out


def hierarchy(name: str, held) -> str:
    res = held.result
    angles, dists, switches, handed = [], [], [], 0
    for k in range(res.frames.shape[0]):
        T = int(res.steps[0, k])
        choice = _choices(res.frames[k], T)
        switches.append(int(np.sum(choice[1:] != choice[:-1])))
        at = np.flatnonzero(choice)
        if at.size == 0:
            continue
        handed += 1
        gcm = res.frames[k, at[0], S_GCM:S_GCM + 2]
        away = res.shepherd[k, at[0]] - gcm
        cos = away @ gcm / (np.linalg.norm(away) * np.linalg.norm(gcm))
        angles.append(float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))
        dists.append(float(np.linalg.norm(away)))
    E = res.frames.shape[0]
    where = f"shepherd {np.median(dists):.0f} from the GCM, {np.median(angles):.0f} deg from behind" if dists else "-"
    return (f"{name}: passed {int(res.passed[0].sum())}/{E}, handed over in {handed}/{E}, {where}, "
            f"switches per episode {np.mean(switches):.1f}")


def concurrent(name: str, held) -> str:
    res = held.result
    counts, final = [], []
    for k in range(res.frames.shape[0]):
        T = int(res.steps[0, k])
        fd, fn = res.frames[k, : T + 1, S_FURTHEST_DIST], res.frames[k, 0, S_FN]
        counts.append(int(np.sum((fd[1:] <= fn) & (fd[:-1] > fn))))
        final.append(float(np.hypot(*res.frames[k, T, S_GCM:S_GCM + 2])))
    return (f"{name}: passed {int(res.passed[0].sum())}/{len(counts)}, {np.mean(counts):.1f} collections per "
            f"episode, GCM ends {np.median(final):.0f} from the goal")


def main() -> None:
    for root in map(Path, sys.argv[1:] or ["docs/results"]):
        replay = Replay(root)
        print(f"== {root}")
        stages(root, replay.seeds)
        for seed in replay.seeds:
            print(f"seed {seed}")
            for name, held in replay.summative(seed).items():
                if name.startswith("hierarchy"):
                    print("  " + hierarchy(name, held))
                elif name.startswith("concurrent"):
                    print("  " + concurrent(name, held))


if __name__ == "__main__":
    main()
