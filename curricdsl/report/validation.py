"""docs/validation.md and its figure: the expert's success over (N, n) beside Strömbom 2014's region."""

from __future__ import annotations

import json
import math
from pathlib import Path

from curricdsl.files import write_atomic
from curricdsl.report.files import write_figure_atomic


def figure(cells, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    Ns = sorted({c.N for c in cells})
    for ax, key, label in ((axes[0], "success_rate", "success rate"), (axes[1], "mean_steps", "mean steps to goal")):
        xs = [c.N for c in cells]
        ys = [c.n / c.N for c in cells]
        vals = [getattr(c, key) if getattr(c, key) is not None else float("nan") for c in cells]
        sc = ax.scatter(xs, ys, c=vals, s=180, marker="s", cmap="viridis" if key == "success_rate" else "magma_r",
                        vmin=0 if key == "success_rate" else None, vmax=1 if key == "success_rate" else None)
        fig.colorbar(sc, ax=ax, label=label)
        grid_N = [N for N in range(min(Ns), max(Ns) + 1)]
        ax.plot(grid_N, [0.53] * len(grid_N), "w--", lw=1.5, label="n = 0.53 N (Strömbom: always above)")
        ax.plot(grid_N, [3 * math.log(N) / N for N in grid_N], "r:", lw=1.5, label="n = 3 log N (rare below)")
        ax.set_xlabel("sheep N")
        ax.set_ylabel("neighbours n / N")
        ax.set_ylim(0, 1.05)
        ax.set_title(f"Strömbom expert: {label}")
        ax.legend(loc="lower right", fontsize=7, facecolor="0.85")
    write_figure_atomic(fig, path)
    plt.close(fig)


def markdown(cells, command: str, figure_name: str, steps: int) -> str:
    lines = [
        "# Validation of the simulator against Strömbom et al. 2014",
        "",
        "Strömbom's expert shepherd (sim.controllers.strombom_policy) herds a flock scattered in the upper-right",
        "quarter of the 150 x 150 field to the goal at the origin; an episode succeeds when the GCM is within",
        f"goal_radius = 10 of the goal with every sheep within f_N of the GCM, within {steps} steps.",
        "Strömbom 2014 report success always for n >= 0.53 N, falling from certain to rare as n goes from",
        "0.53 N down to about 3 log N (for N > 30), and very rare below.",
        "",
        f"Made by: `{command}`",
        "",
        f"![success and steps over (N, n)]({figure_name})",
        "",
        "| N | n | n / N | published region | episodes | success rate | mean steps (successes) |",
        "|---:|---:|---:|---|---:|---:|---:|",
    ]
    for c in cells:
        steps_text = f"{c.mean_steps:.0f}" if c.mean_steps is not None else "-"
        lines.append(f"| {c.N} | {c.n} | {c.n / c.N:.2f} | {c.region} | {c.episodes} | {c.success_rate:.2f} "
                     f"| {steps_text} |")
    agree = _agreement(cells)
    lines += ["", "## Agreement", "", *agree, "", FINDINGS]
    return "\n".join(lines)


FINDINGS = """## Where it differs, and why

The two ends agree with Strömbom 2014: every cell with n >= 0.53 N succeeded in every episode, and every
cell below 3 log N failed. In between, the published success falls gradually from certain at 0.53 N to rare
at 3 log N; here it falls more steeply, from certain at about 0.5 N to rare at about 0.35 N (N = 60, 80) or
0.45 N (N = 40).

What was checked:

- Not the step limit. Re-running the transition band with 12,000 steps instead of 4,000
  (`curricc simulate --sweep DIR --grid-sheep 40 60 80 --grid-fractions 0.15 0.2 0.25 0.3 0.35 0.4 0.45
  --episodes 10 --steps 12000 --seed 1000`) gave the same picture: N = 60 succeeded 0.00 / 0.40 / 1.00 at
  n = 21 / 24 / 27, N = 80 0.00 / 0.10 / 1.00 at n = 24 / 28 / 32. Successful episodes take about 500
  steps at every n; failed ones never finish.
- Not the expert's stopping rule: the slow-down variant (`--slowdown`) and a stop radius of 1 r_a instead of
  3 r_a gave the same rates at N = 60 (0.00, 0.00, 0.15 and 0.00, 0.00, 0.10 at n = 12, 18, 24; 20 episodes).
- A failed episode, recorded (N = 40, n = 14): with few neighbours the flock stays elongated, its furthest
  sheep hovers just beyond f_N (26 to 33 against f_N = 23.4), the expert switches between collecting and
  driving every few steps, and each collecting push moves the whole flock away from the goal: its GCM
  drifted 1,000 units from the goal in 3,000 steps (the field has no walls).

What is left open: Strömbom's start configuration and success test are not given in REFERENCE §1. A
smaller start box (50 x 50 in the upper-right corner) did not widen the band (N = 60: 0.00 at n = 12, 18,
24). Our test demands the whole flock within f_N at the goal; a looser test would count some of the
drifting, elongated flocks as successes. Starts and pass tests are settings (sim.starts, sim.criteria),
so another reading can be tried without code changes.
"""


def _agreement(cells) -> list[str]:
    by_region: dict[str, list] = {}
    for c in cells:
        by_region.setdefault(c.region, []).append(c.success_rate)
    out = []
    for region in ("always succeeds", "falls from certain to rare", "very rare", "not stated (N <= 30)"):
        rates = by_region.get(region)
        if rates:
            out.append(f"- {region} (published): mean success here {sum(rates) / len(rates):.2f} over "
                       f"{len(rates)} cells, lowest {min(rates):.2f}, highest {max(rates):.2f}.")
    return out


def write(cells, out_dir: Path, command: str, steps: int) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    fig_path = out_dir / "validation.png"
    figure(cells, fig_path)
    md_path = out_dir / "validation.md"
    write_atomic(md_path, markdown(cells, command, fig_path.name, steps))
    json_path = out_dir / "validation.json"
    write_atomic(json_path, json.dumps([c.__dict__ | {"region": c.region} for c in cells], indent=1))
    return [md_path, fig_path, json_path]
