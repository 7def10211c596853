"""`curricc bench train`: the real thing, timed: the shipped curriculum's rows trained at the paper strategy.

Each row (collecting, driving, the concurrent network, the baseline) is trained for G generations in a fresh
process on one thread, as `curricc evaluate --workers 2` runs it on a 2-core machine, with its run store
written as in an evaluation. The figures: seconds per generation per row, the shares of rollout, selection
and I/O, and the paper experiment (the four rows x 10 runs x 250 generations) projected in minutes on this
machine's cores. With --against DIR the same is run, row by row and at the same time (one side per core, on a
machine with two or more), by the code in DIR (a git worktree of an older commit, with its own .venv), and the
ratios printed: the side-by-side measurement a
speed-up claim needs, with whether each row computed the same history and best network on both sides.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

from curricdsl.commands.counts import count, max_runs, max_seed

DESCRIPTION = ("seconds per generation of the shipped curriculum's rows at the paper strategy (one thread each, "
               "as an evaluation runs them), the shares of rollout, selection and I/O, the projected paper "
               "experiment; --against DIR times an older checkout in the same run and prints the ratios")

ROWS = ("collect", "drive", "concurrent", "baseline")

# Run in a fresh interpreter, by this checkout or by --against's: only APIs both have.
_WORKER = r"""
import hashlib, json, sys, tempfile, time
from pathlib import Path
from curricdsl.compiler import build
from curricdsl.evaluate import plan, runs
from curricdsl.learn.curriculum import line_settings, strategy_settings
from curricdsl.learn.loop import train

curriculum, name, generations, seed = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
compiled = build(curriculum)
kinds = {"collect": "formative", "drive": "formative", "concurrent": "concurrent", "baseline": "baseline"}
row = next(r for r in plan.rows(compiled) if r.kind == kinds[name] and (r.kind != "formative" or r.instruction == name))
line = line_settings(compiled, row.skill, row.instruction, row.assessment) if row.kind == "formative" else {}
settings = strategy_settings(compiled, line, generations=generations, seed=seed)
try:
    from curricdsl.evaluate.replay import problem as make_problem
except ImportError:  # older checkouts
    make_problem = runs._problem
prob = make_problem(compiled, row)
with tempfile.TemporaryDirectory() as tmp:
    t0 = time.perf_counter()
    result = train(prob, settings, out=Path(tmp) / "run")
    wall = time.perf_counter() - t0
history = result.history
best = hashlib.sha256(result.best.tobytes()).hexdigest()
print(json.dumps({"history": history, "best": best, "wall": wall, "population": settings.population,
                  "episodes": settings.episodes, "paper_generations": strategy_settings(compiled, line).generations}))
"""


def add_arguments(parser) -> None:
    parser.add_argument("--generations", type=count(), default=20, help="generations timed per row (default 20)")
    parser.add_argument("--rows", nargs="+", choices=ROWS, default=list(ROWS), help="rows to time (default all)")
    parser.add_argument("--seed", type=count(0, max_seed), default=1, help="run seed (default 1)")
    parser.add_argument("--runs", type=count(1, max_runs), default=10, help="runs per row in the projection (default 10)")
    parser.add_argument("--curriculum", metavar="FILE", help="curriculum (default: the shipped "
                        "curricula/shepherding.curric of this checkout)")
    parser.add_argument("--against", metavar="DIR", help="also time the checkout in DIR (its .venv/bin/python) "
                        "and print the ratios; it trains its own curricula/shepherding.curric unless --curriculum "
                        "is given")


def checkout_python(root: Path) -> str:
    """The .venv/bin/python of the checkout at `root` (an --against side), or a usage error saying how to make it."""
    from curricdsl.errors import UsageError

    python = root / ".venv" / "bin" / "python"
    if not python.exists():
        raise UsageError(f"{root} has no .venv/bin/python",
                         hint=f"make one: python3 -m venv {root}/.venv && {root}/.venv/bin/pip install -e {root}")
    return str(python)


def _shipped() -> Path:
    return Path(__file__).resolve().parents[2] / "curricula" / "shepherding.curric"


def _start_row(python: str, root: Path, curriculum: Path, name: str, generations: int, seed: int):
    """Start training one row in a fresh process of `python` with `root` first on its path."""
    env = os.environ | {"NUMBA_NUM_THREADS": "1", "PYTHONPATH": str(root)}
    return subprocess.Popen([python, "-c", _WORKER, str(curriculum), name, str(generations + 1), str(seed)],
                            cwd=root, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finish_row(proc, root: Path, name: str) -> dict:
    """Wait for a row started by _start_row; its figures."""
    stdout, stderr = proc.communicate()
    if proc.returncode != 0:
        from curricdsl.errors import WorkError

        raise WorkError(f"timing {name} in {root} failed:\n{stderr.strip()[-2000:]}")
    out = json.loads(stdout.strip().splitlines()[-1])
    rows = out["history"][1:]  # generation 0 includes loading the kernels
    total = sum(r["seconds"] for r in rows)
    rollout = sum(r.get("rollout_seconds", 0.0) for r in rows)
    io = sum(r.get("io_seconds", 0.0) for r in rows)
    per_gen = (out["wall"] - out["history"][0]["seconds"]) / len(rows)  # wall time: whatever the rows record
    return {"row": name, "seconds_per_generation": per_gen, "results": _results(out),
            "rollout_share": rollout / total if total else 0.0, "io_share": io / total if total else 0.0, "selection_share": max(0.0, 1 - (rollout + io) / total)
            if total and io else None, "paper_generations": out["paper_generations"]}


def _results(out: dict) -> str:
    """A digest of what the run computed: its history without the timings, and its best network."""
    rows = [{k: v for k, v in r.items() if "seconds" not in k} for r in out["history"]]
    return hashlib.sha256(json.dumps([rows, out["best"]], sort_keys=True).encode()).hexdigest()


def _projection(rows: list[dict], runs: int, cores: int) -> float:
    """Minutes of the paper experiment: every run of every row, spread over the cores one run per core."""
    return sum(r["seconds_per_generation"] * r["paper_generations"] * runs for r in rows) / cores / 60


def run(args) -> dict:
    from curricdsl.errors import UsageError

    curriculum = Path(args.curriculum) if args.curriculum else _shipped()
    if not curriculum.is_file():
        raise UsageError(f"no curriculum at {curriculum}", hint="give one with --curriculum FILE")
    here = Path(__file__).resolve().parents[2]
    sides = [("this checkout", sys.executable, here)]
    if args.against:
        other = Path(args.against).resolve()
        sides.append(("--against", checkout_python(other), other))
    results: dict[str, list[dict]] = {label: [] for label, _, _ in sides}
    cores = os.cpu_count() or 1
    # Both sides of a row at once, one per core, where there are two: a shared machine's load changes from one
    # minute to the next (the same code's figures moved by 15-40% between processes run one after another), and
    # running at the same time, both sides meet the same. On one core, one after the other.
    together = len(sides) if cores >= len(sides) else 1
    for name in args.rows:
        for first in range(0, len(sides), together):
            started = []
            for label, python, root in sides[first:first + together]:
                # without --curriculum each side trains its own shipped curriculum (an older one may not parse
                # the newer file's statements)
                mine = curriculum if args.curriculum or root == here else root / "curricula" / "shepherding.curric"
                started.append((label, root, _start_row(python, root, mine.resolve(), name, args.generations,
                                                        args.seed)))
            for label, root, proc in started:
                results[label].append(_finish_row(proc, root, name))
    figures = {"generations": args.generations, "cores": cores, "runs": args.runs,
               "sides": {label: {"rows": rows, "paper_experiment_minutes": _projection(rows, args.runs, cores)}
                         for label, rows in results.items()}}
    if args.against:
        new, old = results["this checkout"], results["--against"]
        figures["ratios"] = {n["row"]: o["seconds_per_generation"] / n["seconds_per_generation"]
                             for n, o in zip(new, old)}
        figures["same_results"] = {n["row"]: n["results"] == o["results"] for n, o in zip(new, old)}
        figures["ratio_paper_experiment"] = (figures["sides"]["--against"]["paper_experiment_minutes"]
                                             / figures["sides"]["this checkout"]["paper_experiment_minutes"])
    if not args.json:
        _print(figures, args)
    return figures


def _print(figures: dict, args) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for label, side in figures["sides"].items():
        table = Table(title=f"curricc bench train, {label}: {figures['generations']} generations per row, one "
                      "thread, run store written")
        for col in ("row", "s / generation", "rollout", "selection", "I/O"):
            table.add_column(col, justify="right")
        for r in side["rows"]:
            share = lambda x: "-" if x is None else f"{100 * x:.1f}%"  # noqa: E731
            table.add_row(r["row"], f"{r['seconds_per_generation']:.4f}", share(r["rollout_share"]),
                          share(r["selection_share"]), share(r["io_share"]))
        console.print(table)
        console.print(f"projected paper experiment ({len(side['rows'])} rows x {figures['runs']} runs x 250 "
                      f"generations on {figures['cores']} cores): {side['paper_experiment_minutes']:.1f} minutes")
    if "ratios" in figures:
        text = ", ".join(f"{k} {v:.2f}x" for k, v in figures["ratios"].items())
        console.print(f"speed-up against {args.against}: {text}; paper experiment "
                      f"{figures['ratio_paper_experiment']:.2f}x")
        same = ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in figures["same_results"].items())
        console.print(f"the same history and best network, bit for bit: {same}")
