"""The report's static figures, from stored arrays only: fitness curves, Pareto fronts, footprint heat maps
(the paper's Figure 3), trajectories of recorded generations, reward attribution, revision comparisons.

Every function returns a matplotlib Figure, or None when its data are missing; `png` turns one into bytes.
"""

from __future__ import annotations

import io

import numpy as np

STATS = (("fitness_max", "max", "tab:green"), ("fitness_mean", "mean", "tab:blue"),
         ("fitness_min", "min", "tab:orange"))
SHEPHERD = "tab:red"
SHEEP = "tab:blue"
GOAL = "tab:green"


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def png(fig, dpi: int = 100) -> bytes:
    """The figure as PNG bytes (no timestamp in the metadata), and the figure closed."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    pyplot().close(fig)
    return buf.getvalue()


# ---------------------------------------------------------------- fitness per generation


def history_matrix(histories: list[list[dict]], key: str) -> tuple[np.ndarray, np.ndarray]:
    """(generations (G,), values (runs, G)) with NaN where a run has no such generation."""
    gens = sorted({int(h["generation"]) for hist in histories for h in hist if key in h})
    index = {g: i for i, g in enumerate(gens)}
    values = np.full((len(histories), len(gens)), np.nan)
    for r, hist in enumerate(histories):
        for h in hist:
            if key in h and h[key] is not None:
                values[r, index[int(h["generation"])]] = float(h[key])
    return np.array(gens), values


def _median_band(ax, gens, values, colour, label, runs: int, linestyle="-"):
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            mid = np.nanmedian(values, axis=0)
            lo, hi = np.nanmin(values, axis=0), np.nanmax(values, axis=0)
    ax.plot(gens, mid, color=colour, lw=1.8, ls=linestyle, label=label)
    if runs > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.15, lw=0)


def fitness_curves(label: str, histories: list[list[dict]]):
    """Min, mean and max fitness of the population per generation; median over runs, band = range over runs."""
    histories = [h for h in histories if h]
    if not histories:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.8), constrained_layout=True)
    for key, name, colour in STATS:
        gens, values = history_matrix(histories, key)
        _median_band(ax, gens, values, colour, f"{name} of the population", len(histories))
    runs = len(histories)
    ax.set_title(f"{label}: fitness per generation\n"
                 + (f"median over {runs} runs, shaded: range over runs" if runs > 1 else "one run"), fontsize=10)
    ax.set_xlabel("generation")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel("fitness (reward summed over an episode,\nmean over training episodes)", fontsize=9)
    ax.axhline(0, color="0.6", lw=0.8)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def revision_curves(original_label: str, original: list[list[dict]], revision_label: str,
                    revision: list[list[dict]]):
    """The best and mean fitness per generation of an instruction and its revision, overlaid."""
    original, revision = [h for h in original if h], [h for h in revision if h]
    if not original and not revision:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 3.8), constrained_layout=True)
    for hists, label, colour in ((original, original_label, "tab:gray"), (revision, revision_label, "tab:purple")):
        if not hists:
            continue
        for key, name, style in (("fitness_max", "max", "-"), ("fitness_mean", "mean", "--")):
            gens, values = history_matrix(hists, key)
            _median_band(ax, gens, values, colour, f"{label}: {name}", len(hists), style)
    ax.set_title(f"{revision_label} beside {original_label}: fitness per generation\n"
                 "median over runs, shaded: range over runs", fontsize=10)
    ax.set_xlabel("generation")
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel("fitness")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


# ---------------------------------------------------------------- overview (the paper's Figure 2, bottom)


def overview(rows: list[dict]):
    """Success rate with its 95% interval for every row, and the final best fitness of every run."""
    if not rows:
        return None
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 0.45 * len(rows) + 1.6), constrained_layout=True,
                                      sharey=True)
    y = np.arange(len(rows))[::-1]
    for yi, row in zip(y, rows):
        rate = row.get("success_rate")
        lo, hi = row.get("ci95") or (0.0, 1.0)
        if rate is None:
            left.text(0.02, yi, "no evaluated run", va="center", fontsize=8, color="0.4")
            continue
        left.barh(yi, rate, color="tab:blue" if row["kind"] == "formative" else "tab:purple", alpha=0.7)
        left.errorbar(rate, yi, xerr=[[rate - lo], [hi - rate]], color="k", capsize=3, lw=1)
        left.text(1.03, yi, f"{rate:.0%} [{lo:.0%}, {hi:.0%}]", va="center", fontsize=8)
    left.set_yticks(y, [r["label"] for r in rows], fontsize=8)
    left.set_xlim(0, 1.32)
    left.set_xticks([0, 0.2, 0.4, 0.6, 0.8, 1.0])
    left.set_xlabel("success rate over runs (95% Wilson interval)")
    left.set_title("success rate per row", fontsize=10)
    left.grid(axis="x", alpha=0.3)
    for yi, row in zip(y, rows):
        vals = row.get("fitness_values") or []
        if vals:
            right.scatter(vals, np.full(len(vals), yi), color="k", s=18, zorder=3)
            right.plot([min(vals), max(vals)], [yi, yi], color="0.5", lw=1)
            mean = float(np.mean(vals))
            right.plot([mean, mean], [yi - 0.25, yi + 0.25], color="tab:red", lw=2)
        else:
            right.text(0.5, yi, "not trained", va="center", ha="center", fontsize=8, color="0.4",
                       transform=right.get_yaxis_transform())
    right.set_xlabel("final best fitness of each run (red: mean)")
    right.set_title("final best fitness per run", fontsize=10)
    right.grid(axis="x", alpha=0.3)
    return fig


# ---------------------------------------------------------------- Pareto front


def pareto_fronts(label: str, fronts: list[tuple[int, dict]]):
    """Fitness against active hidden units of every run's final Pareto front."""
    fronts = [(s, f) for s, f in fronts if f is not None and len(f.get("fitness", [])) > 0]
    if not fronts:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 3.8), constrained_layout=True)
    colours = plt.get_cmap("tab10")
    for k, (seed, front) in enumerate(fronts):
        hidden, fitness = np.asarray(front["hidden"]), np.asarray(front["fitness"])
        order = np.argsort(hidden)
        colour = colours(k % 10)
        ax.step(hidden[order], fitness[order], where="post", color=colour, alpha=0.5, lw=1)
        ax.scatter(hidden, fitness, color=colour, s=28, label=f"seed {seed} ({len(hidden)} networks)", zorder=3)
    ax.set_xlabel("active hidden units (minimised)")
    ax.set_ylabel("fitness (maximised)")
    ax.set_title(f"{label}: final Pareto fronts", fontsize=10)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    return fig


# ---------------------------------------------------------------- footprints (the paper's Figure 3)


def valid_positions(array: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """The rows 0..steps[e] of every episode of an (E, T+1, 2) array, stacked to (M, 2), finite only."""
    parts = [array[e, : int(steps[e]) + 1] for e in range(array.shape[0])]
    pts = np.concatenate(parts) if parts else np.zeros((0, 2))
    return pts[np.all(np.isfinite(pts), axis=1)]


def extent(points: list[np.ndarray], world: dict | None) -> tuple[float, float, float, float]:
    side = float((world or {}).get("L", 150.0))
    lo, hi = np.array([0.0, 0.0]), np.array([side, side])
    for p in points:
        if len(p):
            lo = np.minimum(lo, np.percentile(p, 0.5, axis=0))
            hi = np.maximum(hi, np.percentile(p, 99.5, axis=0))
    pad = 0.04 * float(max(hi - lo))
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _density(points: np.ndarray, box, bins: tuple[int, int]) -> np.ndarray:
    x0, x1, y0, y1 = box
    h, _, _ = np.histogram2d(points[:, 0], points[:, 1], bins=bins, range=[[x0, x1], [y0, y1]])
    h = np.log1p(h.T)
    return h / h.max() if h.max() > 0 else h


def _goal(ax, world: dict | None):
    world = world or {}
    gx, gy, r = world.get("goal_x", 0.0), world.get("goal_y", 0.0), world.get("goal_radius", 10.0)
    ax.add_patch(pyplot().Circle((gx, gy), r, fill=False, color=GOAL, lw=1.5, ls="--"))
    ax.plot([gx], [gy], marker="*", color=GOAL, ms=9, ls="none")


def _footprint_image(episodes: list[dict], blue: str, world: dict | None, bins: int):
    """(RGB image, box, ratio): red where the shepherd was, blue where `blue` was, dark where both were."""
    red_pts = np.concatenate([valid_positions(e["shepherd"], e["steps"]) for e in episodes])
    blue_pts = np.concatenate([valid_positions(e[blue], e["steps"]) for e in episodes])
    box = extent([red_pts, blue_pts], world)
    ratio = (box[3] - box[2]) / max(box[1] - box[0], 1e-9)
    cells = (bins, max(10, round(bins * ratio))) if ratio <= 1 else (max(10, round(bins / ratio)), bins)
    s, b = _density(red_pts, box, cells), _density(blue_pts, box, cells)
    return np.stack([1 - b, (1 - s) * (1 - b), 1 - s], axis=-1), box, ratio


def _footprint_axes(ax, title: str, episodes: list[dict], blue: str, world: dict | None, bins: int) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    image, box, _ = _footprint_image(episodes, blue, world, bins)
    ax.imshow(image, origin="lower", extent=box, interpolation="nearest", aspect="equal")
    _goal(ax, world)
    count = sum(len(e["steps"]) for e in episodes)
    name = {"gcm": "GCM of the flock", "furthest": "furthest sheep"}.get(blue, blue)
    ax.set_title(f"{title}\nfootprint over {count} held-out episodes", fontsize=10)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(handles=[Patch(color=SHEPHERD, label="shepherd"), Patch(color=SHEEP, label=name),
                       Line2D([], [], color=GOAL, ls="--", label="goal")], fontsize=8, loc="upper left")


def _usable(episodes, blue: str) -> list[dict]:
    return [e for e in episodes if e is not None and blue in e and "shepherd" in e and len(e["steps"])]


def footprint(label: str, episodes: list[dict], blue: str, world: dict | None, bins: int = 80):
    """Heat map of where the shepherd (red) and the `blue` entity (gcm or furthest) spent the episodes."""
    episodes = _usable(episodes, blue)
    if not episodes:
        return None
    plt = pyplot()
    _, _, ratio = _footprint_image(episodes, blue, world, 10)
    shape = min(max(ratio, 0.3), 1.6)
    fig, ax = plt.subplots(figsize=(5.6 if shape <= 1 else 5.6 / shape + 0.8, 5.6 * min(shape, 1) + 0.9),
                           constrained_layout=True)
    _footprint_axes(ax, label, episodes, blue, world, bins)
    return fig


def footprints(panels: list[tuple[str, list[dict], str]], world: dict | None, bins: int = 80):
    """The paper's Figure 3: one footprint per (label, episodes, blue entity), side by side."""
    panels = [(label, _usable(eps, blue), blue) for label, eps, blue in panels]
    panels = [p for p in panels if p[1]]
    if not panels:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.9), constrained_layout=True,
                             squeeze=False)
    for ax, (label, eps, blue) in zip(axes[0], panels):
        _footprint_axes(ax, label, eps, blue, world, bins)
    return fig


# ---------------------------------------------------------------- trajectories of recorded generations


def generation_panels(count: int, box):
    """A grid of `count` panels, three a row, each shaped like `box` (x0, x1, y0, y1)."""
    plt = pyplot()
    cols = min(count, 3)
    rows = (count + cols - 1) // cols
    ratio = min(max((box[3] - box[2]) / max(box[1] - box[0], 1e-9), 0.4), 1.5)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, (3.6 * ratio + 0.7) * rows + 0.4),
                             constrained_layout=True, squeeze=False)
    for ax in axes.flat[count:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:count])


def generation_title(gens: dict, k: int) -> str:
    steps = int(gens["steps"][k])
    outcome = f"passed at step {steps}" if bool(gens["passed"][k]) else f"not passed in {steps} steps"
    return f"generation {int(gens['generations'][k])}: {outcome}\nfitness {float(gens['fitness'][k]):.4g}"


def generations_box(gens: dict, world: dict | None):
    pts = []
    for k in range(len(gens["generations"])):
        steps = int(gens["steps"][k])
        pts.append(gens["shepherd"][k, : steps + 1])
        pts.append(gens["sheep"][k, : steps + 1].reshape(-1, 2))
    pts = [p[np.all(np.isfinite(p), axis=1)] for p in pts]
    return extent(pts, world)


def trajectories(label: str, gens: dict | None, world: dict | None):
    """Small multiples: each recorded generation's best network on held-out episode 0, whole episode."""
    if gens is None or len(gens.get("generations", [])) == 0:
        return None
    from matplotlib.lines import Line2D

    count = len(gens["generations"])
    box = generations_box(gens, world)
    fig, axes = generation_panels(count, box)
    for k, ax in enumerate(axes):
        steps = int(gens["steps"][k])
        sheep, shepherd = gens["sheep"][k, : steps + 1], gens["shepherd"][k, : steps + 1]
        for i in range(sheep.shape[1]):
            ax.plot(sheep[:, i, 0], sheep[:, i, 1], color=SHEEP, alpha=0.25, lw=0.6)
        ax.scatter(sheep[0, :, 0], sheep[0, :, 1], s=6, color="0.55", zorder=2)
        ax.scatter(sheep[-1, :, 0], sheep[-1, :, 1], s=8, color=SHEEP, zorder=3)
        ax.plot(shepherd[:, 0], shepherd[:, 1], color=SHEPHERD, lw=1.2)
        ax.plot(shepherd[-1, 0], shepherd[-1, 1], marker="o", color=SHEPHERD, ms=5)
        _goal(ax, world)
        ax.set_xlim(box[0], box[1])
        ax.set_ylim(box[2], box[3])
        ax.set_aspect("equal")
        ax.set_title(generation_title(gens, k), fontsize=9)
        ax.set_xlabel("x", fontsize=8)
        ax.set_ylabel("y", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].legend(handles=[Line2D([], [], color=SHEPHERD, label="shepherd path"),
                            Line2D([], [], color=SHEEP, alpha=0.5, label="sheep paths"),
                            Line2D([], [], color="0.55", marker="o", ls="none", ms=3, label="sheep start"),
                            Line2D([], [], color=SHEEP, marker="o", ls="none", ms=3, label="sheep end")],
                   fontsize=6.5, loc="best")
    fig.suptitle(f"{label}: best network of each recorded generation, held-out episode 0", fontsize=10)
    return fig


# ---------------------------------------------------------------- reward attribution


def rule_names(att: dict) -> list[str]:
    return [f"line {int(line)}: {label}" for line, label in zip(att["line"], att["label"])]


def symlog_threshold(totals: np.ndarray) -> float | None:
    """The symlog axis threshold (the second largest total: only the largest is compressed) when the largest rule
    total is over 20 times the next, else None."""
    sizes = np.sort(np.abs(np.asarray(totals, dtype=float)))[::-1]
    sizes = sizes[np.isfinite(sizes)]
    if len(sizes) < 2 or sizes[1] <= 0 or sizes[0] < 20 * sizes[1]:
        return None
    return float(max(sizes[1], 1e-3))


def attribution(label: str, att: dict | None):
    """Cumulative reward of every rule over held-out episode 0, and each rule's total."""
    if att is None or att.get("per_rule") is None or att["per_rule"].ndim != 2 or att["per_rule"].shape[1] == 0:
        return None
    plt = pyplot()
    per_rule = np.asarray(att["per_rule"], dtype=float)
    names = rule_names(att)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True,
                                      gridspec_kw={"width_ratios": [1.6, 1]})
    colours = plt.get_cmap("tab10" if len(names) <= 10 else "tab20")
    steps = np.arange(1, per_rule.shape[0] + 1)
    for k, name in enumerate(names):
        left.plot(steps, np.cumsum(per_rule[:, k]), color=colours(k % 20), lw=1.4, label=name)
    left.plot(steps, np.cumsum(per_rule.sum(axis=1)), color="k", lw=1.8, ls="--", label="total")
    left.axhline(0, color="0.6", lw=0.8)
    totals = per_rule.sum(axis=0)
    scale = symlog_threshold(totals)
    left.set_xlabel("step of the episode")
    left.set_ylabel("cumulative reward" + (" (symlog scale)" if scale else ""))
    left.set_title(f"{label}: reward per rule, cumulative\n(final best network, held-out episode 0)",
                   fontsize=10)
    left.grid(alpha=0.3)
    left.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    y = np.arange(len(names))[::-1]
    right.barh(y, totals, color=[colours(k % 20) for k in range(len(names))])
    right.set_yticks(y, names, fontsize=7)
    right.axvline(0, color="0.4", lw=0.8)
    if scale:  # one rule dwarfs the others (a completion bonus, say): a log scale keeps the rest visible
        left.set_yscale("symlog", linthresh=scale, linscale=3)
        right.set_xscale("symlog", linthresh=scale, linscale=3)
    right.set_xlabel("reward over the episode" + (" (symlog scale)" if scale else ""))
    right.set_title("total per rule", fontsize=10)
    right.grid(axis="x", alpha=0.3)
    return fig
