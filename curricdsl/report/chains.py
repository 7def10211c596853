"""The report's chains: formative lines trained one after another (`after`), their curves end to end, and each
stage's held-out pass rate on its own assessment and on the chain's last one (curriculum learning: does an
early stage already hold the last stage's skill, and does the last stage keep what the early ones learnt?)."""

from __future__ import annotations

import numpy as np

from curricdsl.errors import said
from curricdsl.report import figures as F
from curricdsl.report.document import Heading, Missing, Para, Table
from curricdsl.report.load import Evaluation, Row


def chains_of(evaluation: Evaluation) -> list[list[Row]]:
    """Each chain's rows in stage order, from its first line (one without `after`) to its last."""
    by_key = {r.key: r for r in evaluation.rows}
    after = {r.key: r.summary.get("after") or "" for r in evaluation.rows if r.kind == "formative"}
    nexts: dict[str, list[str]] = {}
    for key, before in after.items():
        if before:
            nexts.setdefault(before, []).append(key)
    chains = []
    for key, before in after.items():
        if before or key not in nexts:
            continue
        chain, current = [by_key[key]], key
        while nexts.get(current):
            current = nexts[current][0]
            chain.append(by_key[current])
        chains.append(chain)
    return chains


def end_to_end(chain: list[Row]) -> list[list[dict]]:
    """Per seed, the stages' histories one after another, generations numbered on from the stage before."""
    seeds = sorted({run.seed for row in chain for run in row.runs})
    out = []
    for seed in seeds:
        rows, offset = [], 0
        for k, row in enumerate(chain):
            run = next((r for r in row.runs if r.seed == seed), None)
            history = run.history if run is not None else []
            rows += [h | {"generation": offset + int(h["generation"]), "stage": k} for h in history]
            offset += len(history)
        out.append(rows)
    return out


def curves(chain: list[Row]):
    """The training pass rate of the best network (comparable across stages) and the best fitness of each stage
    (each on its own scale: the stages sum different rewards), per generation of the whole chain."""
    histories = end_to_end(chain)
    if not any(histories):
        return None
    plt = F.pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True, constrained_layout=True)
    colours = plt.get_cmap("tab10")
    gens, values = F.history_matrix(histories, "best_train_pass_rate")
    F._median_band(top, gens, values, "black", "best network, training episodes", len(histories))
    for k, row in enumerate(chain):
        stage = [[h for h in hist if h["stage"] == k] for hist in histories]
        if not any(stage):
            continue
        g, v = F.history_matrix(stage, "fitness_max")
        scale = np.nanmax(np.abs(v)) if np.isfinite(v).any() and np.nanmax(np.abs(v)) > 0 else 1.0
        F._median_band(bottom, g, v / scale, colours(k % 10), f"stage {k + 1}: {F.short(row.label)} (max {scale:.3g})",
                       len(stage))
        start = min(h["generation"] for hist in stage for h in hist)
        for ax in (top, bottom):
            ax.axvline(start, color=colours(k % 10), lw=0.8, ls=":")
    top.set_ylim(-0.03, 1.03)
    top.set_ylabel("pass rate on the\nstage's own assessment", fontsize=9)
    bottom.set_ylabel("best fitness / its largest\n(each stage its own reward)", fontsize=9)
    bottom.set_xlabel("generation of the chain")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    fig.suptitle(f"The chain {' -> '.join(F.short(r.key.split('/', 1)[1], 30) for r in chain)}: median over runs, "
                 "shaded: range over runs; dotted: a stage begins", fontsize=10)
    return fig


def on_last(evaluation: Evaluation, chain: list[Row], log) -> dict[str, list[float]]:
    """Each stage's final best network of every run, replayed on the held-out episodes of the chain's last
    assessment (run k's for run k): row key -> pass rates in seed order."""
    from curricdsl.evaluate.replay import Replay, held_out, problem

    runs = Replay(evaluation.path, seeds=evaluation.seeds)
    last = runs.rows[chain[-1].key]
    out: dict[str, list[float]] = {}
    for row in chain:
        rates = []
        for run in row.runs:
            store = runs.store(row.key, run.seed)
            if not store.file("best_networks.npz").exists():
                continue
            prob = problem(runs.compiled, last, runs.directory, run.seed)
            held = held_out(prob, store.read_npz("best_networks.npz")["final"], run.seed, runs.episodes)
            rates.append(float(held.report["pass_rate"]))
        out[row.key] = rates
        log(f"chain: {row.key} on {last.assessment}")
    return out


def section(evaluation: Evaluation, image, log=lambda message: None) -> list:
    """The Chains section (nothing when the curriculum trains no line after another)."""
    chains = chains_of(evaluation)
    if not chains:
        return []
    blocks = [Heading(2, "Chains: skills taught in stages", "chains"),
              Para("A line `after` another starts from the final population of the line before (run k from run "
                   "k), with its own assessment, instruction and budget; `until` ends a stage once its best "
                   "network passes that share of its training episodes.")]
    for chain in chains:
        name = " -> ".join(r.key.split("/", 1)[1] for r in chain)
        blocks.append(Heading(3, name, "chain-" + chain[-1].anchor))
        blocks.append(image(curves(chain), f"chain-{chain[-1].anchor}.png",
                            f"The chain {name}: the pass rate of the best network on its stage's training episodes "
                            "(top) and each stage's best fitness, scaled to its largest (bottom), end to end.",
                            "chain curves: no stage has a history",
                            "Two stacked panels over the generations of the whole chain: the training pass rate of "
                            "the best network, and each stage's best fitness in its own colour; dotted lines mark "
                            "where each stage begins."))
        try:
            last = on_last(evaluation, chain, log)
        except Exception as err:  # a replay the stored curriculum cannot make: the table says what is stored
            blocks.append(Missing(f"chain {name}: the stages could not be replayed on the last assessment: "
                                  f"{said(err)}"))
            last = {}
        body = []
        for k, row in enumerate(chain):
            own = [p["pass_rate"] for p in row.summary.get("pass_rates") or []]
            body.append((str(k + 1), row.label, row.summary.get("assessment", ""), _mean(own),
                         f"{row.summary.get('successful_runs', 0)}/{row.summary.get('evaluated_runs', 0)}",
                         _mean(last.get(row.key, []))))
        blocks.append(Table(("stage", "line", "assessment", "held-out pass rate (mean)", "runs passed",
                             f"on {chain[-1].summary.get('assessment', 'the last')} (mean)"), tuple(body),
                            "Each stage's final best network on its own assessment's held-out episodes, and on "
                            "those of the chain's last assessment.", numeric=(0, 3, 5)))
    return blocks


def _mean(values) -> str:
    return f"{np.mean(values):.2f}" if len(values) else "-"
