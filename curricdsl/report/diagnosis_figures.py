"""One figure per diagnosis, over every row it was run on, with its threshold drawn: from the findings' data.

`figure(name, findings, labels)` returns a matplotlib Figure or None (no data); it refuses a diagnosis it has
no figure for.
"""

from __future__ import annotations

import numpy as np

from curricdsl.report.figures import SHEEP, SHEPHERD, pyplot, short

PASSED, FAILED, STARTS = "tab:green", "tab:red", "0.55"


def _rows_axes(count: int, width: float = 7.5):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(width, 0.55 * count + 1.8), constrained_layout=True)
    return fig, ax


def _label_rows(ax, labels: list[str]) -> np.ndarray:
    y = np.arange(len(labels))[::-1]
    ax.set_yticks(y, labels, fontsize=8)
    ax.set_ylim(-0.7, len(labels) - 0.3)
    return y


def _jitter(n: int, width: float = 0.25) -> np.ndarray:
    return np.linspace(-width, width, n) if n > 1 else np.zeros(n)


def farming(findings, labels):
    found = [f for f in findings if f.data.get("repeats")]
    if not found:
        return None
    fig, ax = _rows_axes(len(found))
    y = _label_rows(ax, [labels[f.row] for f in found])
    most = 2.0
    for yi, f in zip(y, found):
        counts = np.concatenate(f.data["repeats"])
        most = max(most, float(counts.max()))
        ax.scatter(counts, yi + _jitter(len(counts)), s=12, color=FAILED if f.fault else "0.3", alpha=0.6)
    ax.axvspan(1.5, most + 0.5, color=FAILED, alpha=0.08, lw=0)  # the farmed region, as the other figures shade theirs
    ax.axvline(1.5, color="k", ls="--", lw=1, label="paid twice or more: farmed")
    ax.set_xlabel("times the most-paid completion reward was paid in a held-out episode")
    ax.set_title("Farming: completion rewards paid per episode\n(one dot per held-out episode)", fontsize=10)
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def standing_still(findings, labels):
    from curricdsl.diagnose.standing_still import ENGAGED, TRAVEL

    found = [f for f in findings if f.data.get("travel")]
    if not found:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    colours = plt.get_cmap("tab10")
    for k, f in enumerate(found):
        travel, engaged = np.concatenate(f.data["travel"]), np.concatenate(f.data["engaged"])
        ax.scatter(travel, engaged, s=14, color=colours(k % 10), alpha=0.6, label=labels[f.row])
    ax.axvspan(-0.02, TRAVEL, color=FAILED, alpha=0.08, lw=0)
    ax.axhspan(-0.02, ENGAGED, color=FAILED, alpha=0.08, lw=0, label="still: hardly moves or never engages")
    ax.set_xlim(-0.02, 1.05)
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlabel("shepherd's path over what full speed covers in the episode")
    ax.set_ylabel("share of steps exerting force on some sheep")
    ax.set_title("Standing still: one dot per held-out episode", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="center right")
    return fig


def hovering(findings, labels):
    from curricdsl.diagnose.hovering import GAP

    found = [f for f in findings if f.data.get("gap")]
    if not found:
        return None
    fig, ax = _rows_axes(len(found))
    y = _label_rows(ax, [labels[f.row] for f in found])
    for yi, f in zip(y, found):
        gap, out = np.concatenate(f.data["gap"]), np.concatenate(f.data["timed_out"]).astype(bool)
        keep = np.isfinite(gap)
        gap, out = np.maximum(gap[keep], 1e-3), out[keep]
        jitter = _jitter(len(gap))
        ax.scatter(gap[out], yi + jitter[out], s=12, color=FAILED, alpha=0.6)
        ax.scatter(gap[~out], yi + jitter[~out], s=12, color=PASSED, alpha=0.4)
    ax.axvline(GAP, color="k", ls="--", lw=1, label=f"gap {GAP:g}: twice the criterion's bound")
    ax.set_xscale("log")
    ax.set_xlabel("gap of the last state to passing (0.001 and below: passing), log scale")
    ax.set_title("Hovering: the gap to passing at each held-out episode's end\n(red: at the step limit; green: "
                 "ended sooner)", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def dominant_rule(findings, labels):
    from curricdsl.diagnose.dominant_rule import SHARE

    found = [f for f in findings if f.data.get("failed")]
    if not found:
        return None
    plt = pyplot()
    fig, ax = _rows_axes(len(found), 9.0)
    y = _label_rows(ax, [f"{labels[f.row]} ({f.data['failed']} episodes)" for f in found])
    colours = plt.get_cmap("tab20")
    for yi, f in zip(y, found):
        share, rules = np.asarray(f.data["share"]), f.data["rules"]
        left = 0.0
        for k in np.argsort(-share):
            if share[k] <= 0:
                break
            ax.barh(yi, share[k], left=left, color=colours(k % 20), edgecolor="white", lw=0.5)
            if share[k] > 0.08:
                ax.text(left + share[k] / 2, yi, short(rules[k]), ha="center", va="center", fontsize=6.5)
            left += share[k]
    ax.axvline(SHARE, color="k", ls="--", lw=1, label=f"{SHARE:.0%}: one rule dominates")
    ax.set_xlim(0, 1)
    ax.set_xlabel("share of the reward earned in the episodes that did not pass, rule by rule")
    ax.set_title("One rule dominating the reward", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    return fig


def hand_over(findings, labels):
    found = [f for f in findings if f.data.get("relative") is not None and "starts" in f.data]
    if not found:
        return None
    plt = pyplot()
    fig, axes = plt.subplots(1, len(found), figsize=(6.2 * len(found), 5.4), constrained_layout=True, squeeze=False)
    for ax, f in zip(axes[0], found):
        starts = np.asarray(f.data["starts"]).reshape(-1, 2)
        ax.scatter(starts[:, 0], starts[:, 1], marker="x", s=22, color=STARTS,
                   label=f"{short(f.data['skill'])}'s training starts")
        for rel, ok in zip(f.data["relative"], f.data["passed"]):
            rel, ok = np.asarray(rel).reshape(-1, 2), np.asarray(ok, dtype=bool)
            ax.scatter(rel[ok, 0], rel[ok, 1], s=16, color=PASSED, alpha=0.7)
            ax.scatter(rel[~ok, 0], rel[~ok, 1], s=16, color=FAILED, alpha=0.7)
        ax.scatter([], [], s=16, color=PASSED, label="hand-over, episode passed")
        ax.scatter([], [], s=16, color=FAILED, label="hand-over, episode failed")
        ax.plot([0], [0], marker="o", color=SHEEP, ms=9, ls="none", label="the flock's GCM")
        ax.annotate("", xy=(-25, 0), xytext=(-5, 0), arrowprops={"arrowstyle": "->", "color": SHEPHERD})
        ax.text(-15, 2, "to the goal", color=SHEPHERD, fontsize=8, ha="center", va="bottom")
        # annotations do not widen the axes: without hand-overs beside the flock the arrow fell outside them
        ax.update_datalim([(-27.0, -2.0), (-3.0, 6.0)])
        if not any(np.asarray(rel).size for rel in f.data["relative"]):
            ax.text(0.5, 0.06, "no episode handed over", transform=ax.transAxes, ha="center", fontsize=9,
                    color=FAILED)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("behind the flock (world units; the goal lies to the left)")
        ax.set_ylabel("beside the flock (world units)")
        ax.set_title(f"{labels[f.row]}:\nthe shepherd where the selector hands over", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    return fig


def diversity(findings, labels):
    from curricdsl.diagnose.diversity import CLONES
    from curricdsl.report.figures import history_matrix

    found = [f for f in findings if f.data.get("history")]
    if not found:
        return None
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    colours = plt.get_cmap("tab10")
    for k, f in enumerate(found):
        histories = [[h | {"distinct_share": h["distinct_survivors"] / max(h["survivors"], 1)} for h in hist]
                     for hist in f.data["history"]]
        gens, share = history_matrix(histories, "distinct_share")
        left.plot(gens, np.nanmedian(share, axis=0), color=colours(k % 10), lw=1.4, label=labels[f.row])
        gens, rates = history_matrix(histories, "mutation_mean")
        right.plot(gens, np.nanmedian(rates, axis=0), color=colours(k % 10), lw=1.4)
    mutation_min = found[0].data["limits"][0]
    left.axhline(CLONES, color="k", ls="--", lw=1, label=f"{CLONES:.0%}: mostly clones")
    left.set_ylim(0, 1.05)
    left.set_xlabel("generation")
    left.set_ylabel("distinct survivors / survivors (median over runs)")
    left.legend(fontsize=7, loc="lower left")
    right.axhline(mutation_min, color="k", ls="--", lw=1, label="collapsed below")
    right.set_yscale("log")
    right.set_xlabel("generation")
    right.set_ylabel("survivors' mean mutation rate (median over runs)")
    right.legend(fontsize=7)
    for ax in (left, right):
        ax.grid(alpha=0.3)
    fig.suptitle("Diversity of the survivors per generation", fontsize=10)
    return fig


def over_fitting(findings, labels):
    found = [f for f in findings if f.data.get("recorded")]
    if not found:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.2), constrained_layout=True)
    colours = plt.get_cmap("tab10")
    for k, f in enumerate(found):
        colour, records = colours(k % 10), f.data["recorded"]
        for rec in records:
            ax.plot(rec.generations, rec.held_out_pass_rate, color=colour, lw=0.7, alpha=0.25)
        gens = records[0].generations
        same = [r for r in records if np.array_equal(r.generations, gens)]
        ax.plot(gens, np.median([r.held_out_pass_rate for r in same], axis=0), color=colour, lw=2,
                label=labels[f.row])
        ax.plot(gens, np.median([r.train_pass_rate for r in same], axis=0), color=colour, lw=1.4, ls=":")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("recorded generation")
    ax.set_ylabel("pass rate of the generation's best network")
    ax.set_title("Over-fitting: held-out pass rate (solid: median over runs, faint: each run)\nand training "
                 "pass rate (dotted: median) of each recorded generation's best network", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return fig


def memorised(findings, labels):
    """Each run's final best network: its training pass rate against its held-out one; above the diagonal by the
    threshold, it learnt its training starts."""
    found = [f for f in findings if len(f.data.get("train", ()))]
    if not found:
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 4.6), constrained_layout=True)
    colours = plt.get_cmap("tab10")
    gap = found[0].threshold  # above the line training = held out + gap
    ax.fill_between([0, 1], [gap, 1 + gap], 1 + gap, color=FAILED, alpha=0.08, lw=0,
                    label=f"training exceeds held out by {gap:g} or more")
    for k, f in enumerate(found):
        ax.scatter(f.data["held_out"], f.data["train"], s=22, color=colours(k % 10), label=labels[f.row],
                   alpha=0.8, edgecolor="none")
    ax.plot([0, 1], [0, 1], color="0.5", lw=0.8, ls="--")
    ax.set_xlim(-0.03, 1.03)
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("held-out pass rate of the final best network")
    ax.set_ylabel("its pass rate on the training episodes")
    ax.set_title("Training against held-out pass rate, one dot per run", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return fig


FIGURES = {"farming": farming, "standing_still": standing_still, "hovering": hovering,
           "dominant_rule": dominant_rule, "hand_over": hand_over, "diversity": diversity,
           "over_fitting": over_fitting, "memorised": memorised}

ALT = {
    "farming": "Dot plot, one row per instruction, of how many times a completion reward was paid in each held-out "
               "episode, with a dashed line where paying twice or more begins.",
    "standing_still": "Scatter of held-out episodes: the shepherd's path as a share of full-speed travel against "
                      "the share of steps on which it pushed a sheep, the still region shaded.",
    "hovering": "Dot plot, one row per instruction, of each held-out episode's gap to passing at its last step, "
                "log scale, episodes at the step limit in red, a dashed line at the hovering threshold.",
    "dominant_rule": "Stacked bars, one per instruction, of each rule's share of the reward earned in episodes that "
                     "did not pass, with a dashed line where one rule dominates.",
    "hand_over": "Scatter in the flock's frame of where the shepherd stood when the selector handed over, passed in "
                 "green and failed in red, against the next skill's training starts as grey crosses.",
    "diversity": "Two line charts per generation: the share of distinct survivors and the survivors' mean "
                 "mutation rate, with dashed thresholds.",
    "over_fitting": "Line chart per instruction of the held-out pass rate of each recorded generation's best "
                    "network, the median over runs bold and each run faint, and the training pass rate dotted.",
    "memorised": "Scatter, one dot per run and a colour per row, of the final best network's training pass rate "
                 "against its held-out pass rate, with the diagonal dashed and the region where training exceeds "
                 "held out by the threshold shaded.",
}


def figure(name: str, findings, labels: dict[str, str]):
    if name not in FIGURES:
        raise KeyError(f"no figure for the diagnosis {name!r}")
    return FIGURES[name](findings, {row: short(label) for row, label in labels.items()})
