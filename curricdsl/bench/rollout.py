"""`curricc bench rollout`: nanoseconds per step of the rollouts training spends its time in, side by side.

A change to the sheep step is measured where it counts: the rollout of a trained row's final population (an
evaluation's seed-1 run, docs/results by default) on that run's own training starts, serial on one thread,
as a generation rolls it out. Its networks herd as late generations do, so the flock is in reach and the
LCM is searched as in most of a run's time, which early generations and replayed states do not show (a
change that was 1.1x in a replay of recorded states measured nothing here). With --against DIR the same
rollouts are run by the code in DIR (a git worktree of an older commit, with its own .venv), each round one
fresh process per side, the sides alternated, one at a time and every one on the same core (pinned):
the least of each side's rounds, their ratio, and whether both computed the same fitness, bit for bit.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from curricdsl.bench.train import checkout_python
from curricdsl.commands.counts import count

DESCRIPTION = ("nanoseconds per step of an evaluation's trained rows rolled out on their training starts (one "
               "thread); --against DIR alternates an older checkout's processes with this one's and prints the "
               "ratios and whether the fitness is the same, bit for bit")

ROWS = ("collect", "drive", "concurrent", "baseline")

# Run in a fresh interpreter, by this checkout or by --against's: only APIs both have.
_WORKER = r"""
import hashlib, json, sys, time
from pathlib import Path
import numpy as np
from curricdsl.compiler import build
from curricdsl.evaluate import plan, runs
from curricdsl.learn.curriculum import line_settings, strategy_settings
from curricdsl.learn.loop import training_seeds
from curricdsl.learn.network import spann_policy
from sim.rollout import rollout

results, name, repeat = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
compiled = build(str(results / "curriculum.curric"))
kinds = {"collect": "formative", "drive": "formative", "concurrent": "concurrent", "baseline": "baseline"}
row = next(r for r in plan.rows(compiled) if r.kind == kinds[name] and (r.kind != "formative" or r.instruction == name))
line = line_settings(compiled, row.skill, row.instruction, row.assessment) if row.kind == "formative" else {}
settings = strategy_settings(compiled, line, seed=1)
try:
    from curricdsl.evaluate.replay import problem as make_problem
except ImportError:  # older checkouts
    make_problem = runs._problem
prob = make_problem(compiled, row)
run = results / ("formative" if row.kind == "formative" else "summative") / name / "seed-1"
if (run / "population.npz").exists():
    population = np.load(run / "population.npz")["params"]
else:  # a finished run may keep only its front: as many copies of it as the population holds
    front = np.load(run / "front.npz")["params"]
    population = np.resize(front, (settings.population, front.shape[1]))
batch = prob.assessment.draw(prob.world, training_seeds(settings, 0))
go = lambda: rollout(prob.world, batch, prob.observe, spann_policy, population, prob.reward, prob.passes,
                     n_obs=prob.n_obs, stop_on_pass=True, parallel=False)
out = go()  # the first call loads the kernels
best = float("inf")
for _ in range(repeat):
    t0 = time.perf_counter()
    out = go()
    best = min(best, time.perf_counter() - t0)
steps = int(out.steps.sum())
print(json.dumps({"ns_per_step": best / steps * 1e9, "steps": steps, "networks": int(population.shape[0]),
                  "fitness": hashlib.sha256(out.fitness.tobytes()).hexdigest()}))
"""


def add_arguments(parser) -> None:
    parser.add_argument("--rows", nargs="+", choices=ROWS, default=["drive", "baseline"],
                        help="rows to time (default drive baseline: the ones the sheep step's LCM dominates)")
    parser.add_argument("--results", metavar="DIR", help="the evaluation whose seed-1 runs are rolled out "
                        "(default: this checkout's docs/results)")
    parser.add_argument("--rounds", type=count(), default=3, help="fresh processes per side and row (default 3)")
    parser.add_argument("--repeat", type=count(), default=3, help="rollouts timed in each process, the least kept "
                        "(default 3)")
    parser.add_argument("--against", metavar="DIR", help="also time the checkout in DIR (its .venv/bin/python), "
                        "alternating with this one, and print the ratios")


def _one_cpu() -> int | None:
    """The CPU every timed process is pinned to (the first this process may use), or None where the platform
    cannot pin: no process moves between cores while it is timed, and both sides run on the same one."""
    if not hasattr(os, "sched_getaffinity"):
        return None
    return min(os.sched_getaffinity(0))


def _time_row(python: str, root: Path, results: Path, name: str, repeat: int, cpu: int | None) -> dict:
    """One fresh process of `python` with `root` first on its path, on `cpu`: the row's figures."""
    from curricdsl.errors import WorkError

    env = os.environ | {"NUMBA_NUM_THREADS": "1", "PYTHONPATH": str(root)}
    pin = (lambda: os.sched_setaffinity(0, {cpu})) if cpu is not None else None
    done = subprocess.run([python, "-c", _WORKER, str(results), name, str(repeat)], cwd=root, env=env,
                          capture_output=True, text=True, preexec_fn=pin)
    if done.returncode != 0:
        raise WorkError(f"rolling out {name} in {root} failed:\n{done.stderr.strip()[-2000:]}",
                        hint="an older checkout may not read a newer evaluation's curriculum: give --results an "
                        "evaluation made by that checkout")
    return json.loads(done.stdout.strip().splitlines()[-1])


def run(args) -> dict:
    from curricdsl.errors import UsageError

    here = Path(__file__).resolve().parents[2]
    results = Path(args.results).resolve() if args.results else here / "docs" / "results"
    if not (results / "curriculum.curric").is_file():
        raise UsageError(f"no evaluation at {results} (it holds no curriculum.curric)",
                         hint="give one with --results DIR, an output directory of `curricc run`")
    if args.rounds < 1 or args.repeat < 1:
        raise UsageError("--rounds and --repeat must be at least 1")
    sides = [("this checkout", sys.executable, here)]
    if args.against:
        other = Path(args.against).resolve()
        sides.append(("--against", checkout_python(other), other))
    rows, cpu = [], _one_cpu()
    for name in args.rows:
        rounds = {label: [] for label, _, _ in sides}
        for _ in range(args.rounds):  # alternated, so that both sides meet the machine's load of that minute
            for label, python, root in sides:
                rounds[label].append(_time_row(python, root, results, name, args.repeat, cpu))
        row = {"row": name, "steps": rounds["this checkout"][0]["steps"],
               "sides": {label: {"ns_per_step": min(r["ns_per_step"] for r in rs),
                                 "rounds": [r["ns_per_step"] for r in rs],
                                 "fitness": rs[0]["fitness"],
                                 "same_in_every_round": len({r["fitness"] for r in rs}) == 1}
                         for label, rs in rounds.items()}}
        if args.against:
            new, old = row["sides"]["this checkout"], row["sides"]["--against"]
            row["ratio"] = old["ns_per_step"] / new["ns_per_step"]
            row["same_fitness"] = new["fitness"] == old["fitness"]
        rows.append(row)
    figures = {"results": str(results), "rounds": args.rounds, "repeat": args.repeat, "cpu": cpu, "rows": rows}
    if not args.json:
        _print(figures, args)
    return figures


def _print(figures: dict, args) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    table = Table(title=f"curricc bench rollout: {figures['results']}'s seed-1 populations on their training "
                  f"starts, one thread, the least of {figures['rounds']} rounds x {figures['repeat']} rollouts")
    table.add_column("row")
    table.add_column("steps", justify="right")
    labels = list(figures["rows"][0]["sides"]) if figures["rows"] else []
    for label in labels:
        table.add_column(f"ns / step, {label}", justify="right")
    if args.against:
        table.add_column("speed-up", justify="right")
        table.add_column("same fitness", justify="right")
    for row in figures["rows"]:
        cells = [row["row"], str(row["steps"])]
        for label in labels:
            side = row["sides"][label]
            rounds = " ".join(f"{v:.0f}" for v in side["rounds"])
            cells.append(f"{side['ns_per_step']:.0f} ({rounds})")
        if args.against:
            cells += [f"{row['ratio']:.3f}x", "yes" if row["same_fitness"] else "NO"]
        table.add_row(*cells)
    console.print(table)
    for row in figures["rows"]:
        for label, side in row["sides"].items():
            if not side["same_in_every_round"]:
                console.print(f"[bold red]{row['row']}, {label}: the rounds computed different fitness: the "
                              "rollout is not deterministic[/]")
