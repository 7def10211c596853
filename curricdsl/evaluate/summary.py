"""summary.json: per row of the evaluation, runs, successes, the success rate with a 95% interval, and each
run's held-out pass rate in seed order; read from the run stores alone (docs/runs.md gives the schema)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from curricdsl.evaluate.plan import Row
from curricdsl.evaluate.stats import wilson
from curricdsl.learn.runstore import DamagedRun, RunStore, read_json_file

# 1: pass_rates an object keyed by seed (as text); 2: pass_rates a list in numeric seed order, diagnoses
SCHEMA_VERSION = 2


def _trained_row(out: Path, row: Row, seeds: list[int]) -> dict:
    rates, fitness, failed, successes = {}, [], [], 0  # rates: seed -> (pass rate, success)
    for s in seeds:
        store = RunStore(out / row.key / f"seed-{s}")
        try:
            if store.file("failed.json").exists():
                failed.append({"seed": s} | store.read_json("failed.json"))
            if not store.exists():
                continue
            info = store.read_json("run.json")
        except DamagedRun as err:  # not evaluated: evaluate's job and verify name the file and the way out
            if not failed or failed[-1]["seed"] != s:  # (the failed job's own failed.json says it already)
                failed.append({"seed": s, "job": f"{row.key} seed {s}", "error": err.message})
            continue
        if info.get("status") != "finished" or "held_out" not in info:
            continue
        rates[s] = (info["held_out"]["pass_rate"], bool(info["held_out"]["success"]))
        successes += bool(info["held_out"]["success"])
        fitness.append(info["best_fitness"])
    return _row_dict(row, seeds, rates, successes, fitness, failed)


def _summative_row(out: Path, row: Row, seeds: list[int]) -> dict:
    rates, successes, failed = {}, 0, []
    fitness = []
    for s in seeds:
        path = out / "summative" / f"seed-{s}.json"
        if not path.exists():
            continue
        try:
            variant = read_json_file(path).get("variants", {}).get(row.variant)
        except DamagedRun:  # not evaluated; verify names the file
            continue
        if variant is None:
            continue
        rates[s] = (variant["pass_rate"], bool(variant["success"]))
        successes += bool(variant["success"])
    if row.trained:
        trained = _trained_row(out, row, seeds)
        fitness, failed = trained["fitness_values"], trained["failed"]
    return _row_dict(row, seeds, rates, successes, fitness, failed)


def _row_dict(row: Row, seeds, rates: dict, successes: int, fitness: list, failed: list) -> dict:
    n = len(rates)
    lo, hi = wilson(successes, n)
    f = np.array(fitness, dtype=float)
    return {
        "key": row.key, "kind": row.kind, "label": row.label, "skill": row.skill, "instruction": row.instruction,
        "assessment": row.assessment, "revises": row.revises, "after": row.after, "needs": list(row.needs),
        "runs": len(seeds), "evaluated_runs": n,
        "successful_runs": successes, "success_rate": successes / n if n else None, "ci95": [lo, hi],
        "pass_rates": [{"seed": k, "pass_rate": rate, "success": ok} for k, (rate, ok) in sorted(rates.items())],
        "fitness": None if f.size == 0 else {"min": float(f.min()), "mean": float(f.mean()),
                                             "sd": float(f.std(ddof=1)) if f.size > 1 else 0.0,
                                             "max": float(f.max())},
        "fitness_values": [float(x) for x in f], "failed": failed,
    }


def summarise(out: Path, rows: list[Row], seeds: list[int], meta: dict, diagnoses: list[dict] = ()) -> dict:
    """The summary of the evaluation in `out`; `diagnoses` as Finding.as_json gives them."""
    table = []
    for row in rows:
        if row.kind == "formative":
            table.append(_trained_row(out, row, seeds))
        else:
            table.append(_summative_row(out, row, seeds))
    return meta | {"schema_version": SCHEMA_VERSION, "seeds": seeds, "rows": table, "diagnoses": list(diagnoses)}


def pass_rates(row: dict) -> list[dict]:
    """A summary row's per-run pass rates as schema 2 writes them, from a summary of either schema."""
    rates = row.get("pass_rates") or []
    if isinstance(rates, dict):  # schema 1: keyed by the seed as text, in text order
        return [{"seed": int(k), "pass_rate": v, "success": None} for k, v in sorted(rates.items(),
                                                                                      key=lambda kv: int(kv[0]))]
    return sorted(rates, key=lambda r: int(r["seed"]))
