"""The report's tables: the results (fitness and success rate over runs), the runs of a row, the settings
(generated from the settings models' field descriptions), versions and hashes."""

from __future__ import annotations

import hashlib
import json

from curricdsl.evaluate.summary import pass_rates
from curricdsl.report.document import Table, literal
from curricdsl.report.load import Evaluation, Row

RESULTS_HEADER = ("row", "assessment", "runs", "min", "mean ± sd", "max", "success rate [95% CI]",
                  "held-out pass rate by seed")
RESULTS_CAPTION = ("Min, mean ± sd (no sd for one run) and max of the final best fitness over runs; a run succeeds "
                   "when its final best network passes its assessment on the required share of held-out episodes; 95% Wilson "
                   "interval of the success rate; each run's held-out pass rate after its seed.")


def number(x, digits: int = 1) -> str:
    """`x` with thousands separators and `digits` decimals; "-" for None or NaN, the text of anything else."""
    if x is None:
        return "-"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if x != x:
        return "-"
    return f"{x:,.{digits}f}"


def rate(x) -> str:
    return "-" if x is None else f"{100 * float(x):.0f}%"


def success(row: dict) -> str:
    if row.get("success_rate") is None:
        return "- (no evaluated run)"
    lo, hi = row.get("ci95") or (0.0, 1.0)
    return f"{rate(row['success_rate'])} ({row['successful_runs']}/{row['evaluated_runs']}) [{rate(lo)}, {rate(hi)}]"


def by_seed(row: dict) -> str:
    """Each run's held-out pass rate after its seed, in seed order: "1: 0.95, 2: 0.90"."""
    return ", ".join(f"{r['seed']}: {number(r['pass_rate'], 2)}" for r in pass_rates(row)) or "-"


def results_cells(row: dict) -> tuple[str, ...]:
    f = row.get("fitness")
    runs = f"{row.get('evaluated_runs', 0)}/{row.get('runs', 0)}"
    if row.get("failed"):
        runs += f" ({len(row['failed'])} failed)"
    passes = by_seed(row)
    if f is None:
        fit = ("-", "-", "-")
    else:
        # one run has no spread (summary.json keeps sd 0 for it): "63.9 ± 0.0" read as runs that agreed
        spread = f" ± {number(f['sd'])}" if row.get("evaluated_runs", 0) > 1 else ""
        fit = (number(f["min"]), f"{number(f['mean'])}{spread}", number(f["max"]))
    return (row["label"], row.get("assessment", ""), runs, *fit, success(row), passes)


def results(rows: list[dict], caption: str = RESULTS_CAPTION) -> Table:
    return Table(RESULTS_HEADER, tuple(results_cells(r) for r in rows), caption, numeric=(2, 3, 4, 5),
                 classes=tuple("revision" if r.get("revises") else "" for r in rows))


# ---------------------------------------------------------------- the runs of one row


def runs_table(row: Row, evaluation: Evaluation) -> Table:
    if row.trained or row.kind not in ("hierarchy", "expert"):
        header = ("seed", "status", "generations", "final best fitness", "active hidden", "front size",
                  "held-out passed", "pass rate", "mean steps", "success")
        body = []
        for run in row.runs:
            info = run.info or {}
            held = info.get("held_out") or {}
            note = run.status + (f": {run.error}" if run.error else "")
            if info.get("reused_from"):  # copied by `evaluate --reuse`: say from where, for provenance
                note += f", reused from {info['reused_from']}"
            note += "".join(f" (unreadable {p})" for p in run.problems)
            body.append((str(run.seed), note, str(info.get("generations_done", "-")),
                         number(info.get("best_fitness")), str(info.get("best_hidden", "-")),
                         str(info.get("front_size", "-")),
                         f"{held.get('passed', '?')}/{held.get('episodes', '?')}" if held else "-",
                         number(held.get("pass_rate"), 2), number(held.get("mean_steps"), 0),
                         {True: "yes", False: "no"}.get(held.get("success"), "-")))
        return Table(header, tuple(body), f"Runs of {row.label} on {row.summary.get('assessment', '')}: "
                     "held-out episodes use seeds no training run saw.", numeric=(0, 2, 3, 4, 5, 7, 8))
    header = ("seed", "status", "held-out passed", "pass rate", "mean steps", "success")
    body = []
    for run in row.runs:
        v = (evaluation.summative.get(run.seed) or {}).get("variants", {}).get(row.variant) or {}
        status = run.status if run.status != "episodes" else "evaluated"
        body.append((str(run.seed), status, f"{v.get('passed', '?')}/{v.get('episodes', '?')}" if v else "-",
                     number(v.get("pass_rate"), 2), number(v.get("mean_steps"), 0),
                     {True: "yes", False: "no"}.get(v.get("success"), "-")))
    return Table(header, tuple(body), f"Summative runs of {row.label} on {row.summary.get('assessment', '')}.",
                 numeric=(0, 3, 4))


def summative_variants(evaluation: Evaluation) -> Table | None:
    """Held-out pass rate of every summative variant per seed: the four compared on the same episodes."""
    if not evaluation.summative:
        return None
    order = ("hierarchy", "concurrent", "baseline", "expert")

    def place(key: str) -> tuple:
        # the summative assessment's variants first, then each later assessment's (kind@assessment), by name:
        # a set's order would change with the process's string hashing, and the report with it
        kind, _, assessment = key.partition("@")
        return (assessment, order.index(kind) if kind in order else len(order), kind)

    kinds = sorted({k for data in evaluation.summative.values() for k in data.get("variants", {})}, key=place)
    body = []
    for seed in evaluation.seeds:
        variants = (evaluation.summative.get(seed) or {}).get("variants", {})
        body.append((str(seed), *(number(variants[k].get("pass_rate"), 2) + (" ✓" if variants[k].get("success") else "")
                                  if k in variants else "missing" for k in kinds)))
    return Table(("seed", *kinds), tuple(body), "Held-out pass rate of each summative variant per seed, all on "
                 "the same episodes (✓: the run passes its assessment).", numeric=tuple(range(len(kinds) + 1)))


# ---------------------------------------------------------------- settings


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return str(value)


def _resolved(evaluation: Evaluation, section: str) -> dict[str, dict[str, str]]:
    """field -> {resolved value -> the rows having it}, from the first finished run's settings.json of each row."""
    out: dict[str, dict[str, list[str]]] = {}
    for row in evaluation.rows:
        run = next((r for r in row.runs if r.settings), None)
        if run is None:
            continue
        for name, value in (run.settings.get(section) or {}).items():
            out.setdefault(name, {}).setdefault(_fmt(value), []).append(row.instruction or row.kind)
    return {k: {v: ", ".join(rows) for v, rows in vals.items()} for k, vals in out.items()}


def _value_cell(values: dict[str, str] | None) -> str:
    if not values:
        return "-"
    if len(values) == 1:
        return next(iter(values))
    return "; ".join(f"{v} ({rows})" for v, rows in values.items())


def strategy_table(evaluation: Evaluation) -> Table:
    from curricdsl.learn.problem import TrainSettings

    resolved = _resolved(evaluation, "strategy")
    body = []
    for name, f in TrainSettings.model_fields.items():
        value = ", ".join(str(s) for s in evaluation.seeds) + " (one per run)" if name == "seed" else \
            _value_cell(resolved.get(name))
        body.append((name, f.description or "", _fmt(f.default), value))
    return Table(("setting", "description", "default", "value in these runs"), tuple(body),
                 "The learner's settings (curricdsl.learn.problem.TrainSettings), resolved from settings.json.")


def world_table(evaluation: Evaluation) -> Table:
    from sim.settings import describe_fields

    resolved = _resolved(evaluation, "world")
    body = tuple((name, description, default, _value_cell(resolved.get(name)))
                 for name, default, description in describe_fields())
    return Table(("setting", "description", "default", "value in these runs"), body,
                 "The world (sim.settings.WorldSettings), resolved from settings.json.")


def assessment_table(evaluation: Evaluation) -> Table:
    seen, body = set(), []
    for row in evaluation.rows:
        run = next((r for r in row.runs if r.settings), None)
        a = (run.settings.get("assessment") if run else None) or {}
        if not a or a.get("name") in seen:
            continue
        seen.add(a.get("name"))
        held = next((r.info["held_out"]["episodes"] for r in row.runs if r.info and r.info.get("held_out")), None)
        body.append((a.get("name", "-"), _start(a.get("sheep")), _start(a.get("shepherd")), str(a.get("steps", "-")),
                     str(a.get("episodes", "-")), "-" if held is None else str(held), _fmt(a.get("pass_rate", "-"))))
    return Table(("assessment", "sheep start", "shepherd start", "steps", "episodes (curriculum)",
                  "held-out episodes (these runs)", "required pass rate"), tuple(body),
                 "The assessments the trained rows ran on, from settings.json.", numeric=(3, 4, 5, 6))


def _start(start) -> str:
    if not isinstance(start, dict):
        return "-"
    rest = {k: v for k, v in start.items() if k != "kind"}
    return f"{start.get('kind', '?')} " + ", ".join(f"{k} {_fmt(v)}" for k, v in rest.items())


def preset_table(evaluation: Evaluation) -> Table | None:
    from curricdsl.evaluate.presets import Preset

    preset = evaluation.summary.get("preset")
    if not isinstance(preset, dict):
        return None
    body = tuple((name, f.description or "", _fmt(preset.get(name)) if preset.get(name) is not None
                  else "(the curriculum's)") for name, f in Preset.model_fields.items())
    return Table(("preset field", "description", "value"), body,
                 f"The preset `{preset.get('name', '?')}` of `curricc evaluate` (overrides of the curriculum's strategy).")


# ---------------------------------------------------------------- versions, seeds, hashes


def provenance(evaluation: Evaluation) -> Table:
    import matplotlib

    from curricdsl import __version__

    s = evaluation.summary
    cur = s.get("curriculum") or {}
    body = [("curriculum", f"{cur.get('name', '-')} ({literal(cur.get('path', '-'))})"),
            ("curriculum sha256 (summary.json)", cur.get("hash", "-"))]
    if evaluation.source is not None:
        digest = hashlib.sha256((evaluation.path / "curriculum.curric").read_bytes()).hexdigest()
        body.append(("sha256 of DIR/curriculum.curric", digest + (" (matches)" if digest == cur.get("hash")
                                                                  else " (DIFFERS from summary.json)")))
    hashes = {r.settings.get("source_hash") for row in evaluation.rows for r in row.runs if r.settings}
    if hashes:
        body.append(("source hash of the runs", ", ".join(sorted(h or "-" for h in hashes))
                     + (" (all match)" if hashes == {cur.get("hash")} else " (some DIFFER)")))
    versions: dict[str, set[str]] = {}
    for row in evaluation.rows:
        for run in row.runs:
            for k, v in ((run.settings or {}).get("versions") or {}).items():
                versions.setdefault(k, set()).add(str(v))
    body.append(("curricdsl that evaluated", str(s.get("curricdsl", "-"))))
    body += [(f"{k} in the runs", ", ".join(sorted(v))) for k, v in sorted(versions.items())]
    body.append(("this report", f"curricdsl {__version__}, matplotlib {matplotlib.__version__}"))
    preset = s.get("preset") or {}
    body.append(("preset", str(preset.get("name", "-"))))
    body.append(("run seeds", ", ".join(str(x) for x in evaluation.seeds) or "-"))
    held = _held_out_seeds(evaluation)
    body.append(("training episode seeds", "seed × 10,000,000 + k (docs/runs.md)"))
    body.append(("held-out episode seeds", held))
    return Table(("what", "value"), tuple(body), "Versions, seeds and hashes.")


def _held_out_seeds(evaluation: Evaluation) -> str:
    parts = []
    for seed in evaluation.seeds:
        for row in evaluation.rows:
            run = next((r for r in row.runs if r.seed == seed and r.episodes is not None), None)
            if run is not None and len(run.episodes.get("seeds", [])):
                e = run.episodes["seeds"]
                parts.append(f"run {seed}: {int(e.min())}..{int(e.max())} ({len(e)})")
                break
    return "; ".join(parts) or "-"
