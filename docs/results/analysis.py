"""The figures docs/results/README.md quotes, from the run stores alone:

- concurrent and baseline: collections per held-out episode (the flock becoming collected, furthest_dist
  falling to f_N or below) and where the GCM ends;
- hierarchy: where the shepherd stands when the selector hands over to the driver (the first collected step),
  as a distance from the GCM and an angle from straight behind the flock (0 degrees: on the line from the goal
  through the GCM, beyond the flock), against the passed episodes.

    python docs/results/analysis.py docs/results [docs/results/revised]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

F_N = 2.0 * 20 ** (2 / 3)  # r_a N^(2/3) with r_a = 2, N = 20 (the shipped curriculum's world)


def _seeds(row: Path):
    return sorted((d for d in row.glob("seed-*") if (d / "episodes.npz").exists()), key=lambda p: int(p.name[5:]))


def _furthest_dist(e, k: int) -> np.ndarray:
    T = int(e["steps"][k])
    return np.hypot(*(e["furthest"][k, :T + 1] - e["gcm"][k, :T + 1]).T)


def collections(root: Path, row: str) -> None:
    print(f"{row}: collections per held-out episode, final GCM-goal distance (median; the goal is the origin)")
    for d in _seeds(root / "summative" / row):
        e = np.load(d / "episodes.npz")
        counts, final = [], []
        for k in range(e["gcm"].shape[0]):
            fd = _furthest_dist(e, k)
            counts.append(int(np.sum((fd[1:] <= F_N) & (fd[:-1] > F_N))))
            final.append(float(np.hypot(*e["gcm"][k, int(e["steps"][k])])))
        start = float(np.median(np.hypot(*e["gcm"][:, 0].T)))
        print(f"  {d.name}: {np.mean(counts):.1f} collections, GCM ends {np.median(final):.0f} from the goal "
              f"(starts {start:.0f}), passed {int(e['passed'].sum())}/{len(counts)}")


def hand_over(root: Path) -> None:
    print("hierarchy: the shepherd at the hand-over to the driver (medians over the episodes that hand over)")
    for d in _seeds(root / "summative" / "hierarchy"):
        e = np.load(d / "episodes.npz")
        angles, dists, passed = [], [], []
        for k in range(e["gcm"].shape[0]):
            at = np.flatnonzero(_furthest_dist(e, k) <= F_N)
            if at.size == 0:
                continue
            away, behind = e["shepherd"][k, at[0]] - e["gcm"][k, at[0]], e["gcm"][k, at[0]]
            cos = away @ behind / (np.linalg.norm(away) * np.linalg.norm(behind))
            angles.append(float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))
            dists.append(float(np.linalg.norm(away)))
            passed.append(bool(e["passed"][k]))
        print(f"  {d.name}: handed over in {len(angles)}/{e['gcm'].shape[0]}, passed {int(e['passed'].sum())}; "
              f"shepherd {np.median(dists):.0f} from the GCM, {np.median(angles):.0f} degrees from behind")


def main() -> None:
    for root in map(Path, sys.argv[1:] or ["docs/results"]):
        print(f"== {root}")
        for row in ("concurrent", "baseline"):
            if (root / "summative" / row).is_dir():
                collections(root, row)
        hand_over(root)


if __name__ == "__main__":
    main()
