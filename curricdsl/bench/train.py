"""`curricc bench train`: seconds per generation of SPANN-R and the share spent outside the batch rollout."""

from __future__ import annotations

DESCRIPTION = ("seconds per generation for population 50, one 1500-step episode each, N = 40, on all cores, "
               "and the share of it outside the rollout (selection, reproduction, logging, checkpoint)")


def add_arguments(parser) -> None:
    parser.add_argument("--generations", type=int, default=6, help="generations timed (default 6)")
    parser.add_argument("--population", type=int, default=50)
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--sheep", type=int, default=40)
    parser.add_argument("--checkpoint", action="store_true", help="also write the run store every generation")


def _problem(N: int, steps: int):
    from curricdsl.bench.kernels import paper_inputs
    from curricdsl.learn.problem import Assessment, Problem
    from sim.criteria import goal_progress, never
    from sim.settings import WorldSettings
    from sim.starts import Scattered, ShepherdAt

    world = WorldSettings(N=N, n=N // 2 + 1)
    assessment = Assessment("bench", Scattered(box=(75, 75, 150, 150)), ShepherdAt(point=(0.0, 0.0)), steps)
    return Problem("bench", "goal_progress", world, paper_inputs, 9, goal_progress, never, assessment)


def run(args) -> dict:
    import tempfile
    from pathlib import Path

    import numba
    import numpy as np

    from curricdsl.learn.loop import train
    from curricdsl.learn.problem import TrainSettings

    problem = _problem(args.sheep, args.steps)
    settings = TrainSettings(population=args.population, generations=args.generations + 1, parents=8,
                             hidden=20, episodes=1, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run" if args.checkpoint else None
        rows = train(problem, settings, out=out).history[1:]  # generation 0 includes compiling or loading kernels
    total = np.array([r["seconds"] for r in rows])
    inside = np.array([r["rollout_seconds"] for r in rows])
    figures = {
        "population": args.population, "steps": args.steps, "N": args.sheep, "threads": numba.get_num_threads(),
        "seconds_per_generation": float(np.median(total)),
        "rollout_seconds_per_generation": float(np.median(inside)),
        "share_outside_rollout": float(np.median((total - inside) / total)),
        "sheep_steps_per_second": float(args.population * args.steps * args.sheep / np.median(inside)),
        "paper_experiment_minutes": float(np.median(total)) * 3 * 10 * 250 / 60,
        "checkpoint": bool(args.checkpoint),
    }
    if not args.json:
        from rich.console import Console
        from rich.table import Table

        table = Table(title="curricc bench train (median over generations; episodes run to the step limit)")
        table.add_column("figure")
        table.add_column("value", justify="right")
        for key, value in figures.items():
            table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
        Console().print(table)
    return figures
