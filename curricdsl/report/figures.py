"""The report's charts, from stored arrays only: fitness curves, the overview, Pareto fronts, reward
attribution, revision comparisons (maps of the field are in maps.py).

Every function returns a matplotlib Figure, or None when its data are missing; `png` turns one into bytes.
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np

STATS = (("fitness_max", "max", "tab:green"), ("fitness_mean", "mean", "tab:blue"),
         ("fitness_min", "min", "tab:orange"))
SHEPHERD = "tab:red"
SHEEP = "tab:blue"
GOAL = "tab:green"
NAME_WIDTH = 24  # the longest name in the shipped curriculum's row labels is 17 characters (shepherd_side_env)


def short(text: str, width: int = NAME_WIDTH) -> str:
    """A label as a figure shows it: each name in it longer than `width` characters with its middle elided
    (its first 12 and last 11 characters kept), the words around it too, so that two rows' labels still differ. Names may be 80
    characters and a row's label holds two or three: drawn whole, a tick label took the width of the plot and a
    title or a legend ran off the figure."""
    keep = width - 1

    def elide(m: re.Match) -> str:
        name = m[0]
        return f"{name[:keep - keep // 2]}…{name[len(name) - keep // 2:]}"

    return re.sub(rf"\w{{{width + 1},}}", elide, str(text))


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def png(fig, dpi: int = 100) -> bytes:
    """The figure as PNG bytes, and the figure closed. The image is mapped onto a palette of 256 colours (charts
    are flat colours and smooth ramps, which it keeps): a third of the bytes of a full-colour PNG, and no
    timestamp in the file."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    pyplot().close(fig)
    buf.seek(0)
    with Image.open(buf) as image:
        palette = image.convert("RGB").quantize(colors=256, method=Image.Quantize.FASTOCTREE,
                                                dither=Image.Dither.NONE)
    out = io.BytesIO()
    palette.save(out, format="PNG")
    return out.getvalue()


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
    with warnings.catch_warnings():  # a generation no run reached is NaN, silently
        warnings.simplefilter("ignore", RuntimeWarning)
        mid = np.nanmedian(values, axis=0)
        lo, hi = np.nanmin(values, axis=0), np.nanmax(values, axis=0)
    ax.plot(gens, mid, color=colour, lw=1.8, ls=linestyle, label=label)
    if runs > 1:
        ax.fill_between(gens, lo, hi, color=colour, alpha=0.15, lw=0)


def fitness_curves(label: str, histories: list[list[dict]]):
    """Min, mean and max fitness of the population per generation; median over runs, band = range over runs."""
    label = short(label)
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
    """An instruction and its revision per generation. Their fitnesses are sums of different rewards, so they get
    a panel each on their own scale; the criterion's pass rate of the best network on the training episodes is
    the one measure they share, so it is overlaid on one axis."""
    original, revision = [h for h in original if h], [h for h in revision if h]
    if not original and not revision:
        return None
    plt = pyplot()
    fig, (shared, *own) = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
    original_label, revision_label = short(original_label), short(revision_label)
    rows = ((original, original_label, "tab:gray"), (revision, revision_label, "tab:purple"))
    for (hists, label, colour), ax in zip(rows, own):
        ax.set_title(f"{label}: fitness", fontsize=9)
        ax.grid(alpha=0.3)
        ax.set_xlabel("generation")
        if not hists:
            ax.text(0.5, 0.5, "no fitness history", transform=ax.transAxes, ha="center", va="center")
            continue
        for key, name, style in (("fitness_max", "max", "-"), ("fitness_mean", "mean", "--")):
            gens, values = history_matrix(hists, key)
            _median_band(ax, gens, values, colour, name, len(hists), style)
        ax.legend(loc="best", fontsize=7)
        gens, values = history_matrix(hists, "best_train_pass_rate")
        if np.isfinite(values).any():
            _median_band(shared, gens, values, colour, label, len(hists))
    shared.set_title("pass rate of the best network\non the training episodes (comparable)", fontsize=9)
    shared.set_ylim(-0.03, 1.03)
    shared.set_xlabel("generation")
    shared.grid(alpha=0.3)
    shared.legend(loc="best", fontsize=7)
    for ax in (shared, *own):
        ax.xaxis.get_major_locator().set_params(integer=True)
    fig.suptitle(f"{revision_label} beside {original_label}, per generation: median over runs, "
                 "shaded: range over runs", fontsize=10)
    return fig


# ---------------------------------------------------------------- overview: success rate and final fitness per row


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
    left.set_yticks(y, [short(r["label"]) for r in rows], fontsize=8)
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
    label = short(label)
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


# ---------------------------------------------------------------- reward attribution


def rule_names(att: dict) -> list[str]:
    return [f"line {int(line)}: {short(label)}" for line, label in zip(att["line"], att["label"])]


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
    label = short(label)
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
