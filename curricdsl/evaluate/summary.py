"""summary.json: per row of the evaluation, runs, successes, the success rate with a 95% interval, and each
run's held-out pass rate; read from the run stores alone."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from curricdsl.evaluate.plan import Row
from curricdsl.learn.runstore import RunStore


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95% by default); (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # the interval always holds p; rounding can put an end a hair inside it (10 of 10: 0.9999999999999999)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def _trained_row(out: Path, row: Row, seeds: list[int]) -> dict:
    pass_rates, fitness, failed, successes = {}, [], [], 0
    for s in seeds:
        store = RunStore(out / row.key / f"seed-{s}")
        if store.file("failed.json").exists():
            failed.append({"seed": s} | json.loads(store.file("failed.json").read_text()))
        if not store.exists():
            continue
        info = store.read_json("run.json")
        if info.get("status") != "finished" or "held_out" not in info:
            continue
        pass_rates[s] = info["held_out"]["pass_rate"]
        successes += bool(info["held_out"]["success"])
        fitness.append(info["best_fitness"])
    return _row_dict(row, seeds, pass_rates, successes, fitness, failed)


def _summative_row(out: Path, row: Row, seeds: list[int]) -> dict:
    pass_rates, successes, failed = {}, 0, []
    fitness = []
    for s in seeds:
        path = out / "summative" / f"seed-{s}.json"
        if not path.exists():
            continue
        variant = json.loads(path.read_text()).get("variants", {}).get(row.kind)
        if variant is None:
            continue
        pass_rates[s] = variant["pass_rate"]
        successes += bool(variant["success"])
    if row.trained:
        trained = _trained_row(out, row, seeds)
        fitness, failed = trained["fitness_values"], trained["failed"]
    return _row_dict(row, seeds, pass_rates, successes, fitness, failed)


def _row_dict(row: Row, seeds, pass_rates: dict, successes: int, fitness: list, failed: list) -> dict:
    n = len(pass_rates)
    lo, hi = wilson(successes, n)
    f = np.array(fitness, dtype=float)
    return {
        "key": row.key, "kind": row.kind, "label": row.label, "skill": row.skill, "instruction": row.instruction,
        "assessment": row.assessment, "revises": row.revises, "runs": len(seeds), "evaluated_runs": n,
        "successful_runs": successes, "success_rate": successes / n if n else None, "ci95": [lo, hi],
        "pass_rates": {str(k): v for k, v in sorted(pass_rates.items())},
        "fitness": None if f.size == 0 else {"min": float(f.min()), "mean": float(f.mean()),
                                             "sd": float(f.std(ddof=1)) if f.size > 1 else 0.0,
                                             "max": float(f.max())},
        "fitness_values": [float(x) for x in f], "failed": failed,
    }


def summarise(out: Path, rows: list[Row], seeds: list[int], meta: dict) -> dict:
    table = []
    for row in rows:
        if row.kind == "formative":
            table.append(_trained_row(out, row, seeds))
        else:
            table.append(_summative_row(out, row, seeds))
    return meta | {"seeds": seeds, "rows": table}
