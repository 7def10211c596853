"""`curricc simulate`: episodes of a hand-written controller (Strömbom's expert or a random walker)."""

from __future__ import annotations

import json

from curricdsl.commands.options import DIR, add_command
from curricdsl.errors import UsageError

HELP = "run a hand-written shepherd in the Strömbom world and report its success"


def add_parser(sub) -> None:
    p = add_command(
        sub, "simulate", HELP,
        "Run seeded episodes of a hand-written controller from sheep scattered in the upper-right "
        "quarter of the field to the goal at the origin; report the success rate and completion steps.",
    )
    p.add_argument("--controller", choices=("strombom", "random"), default="strombom",
                   help="strombom: the expert heuristic; random: a random walker (default: strombom)")
    p.add_argument("--sheep", "-N", type=int, default=40, help="number of sheep N (default 40)")
    p.add_argument("--neighbours", "-n", type=int, default=None,
                   help="nearest neighbours n in a sheep's LCM (default: N // 2 + 1, i.e. > 0.53 N for N > 2)")
    p.add_argument("--episodes", type=int, default=20, help="episodes to run (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode; episode k uses seed + k")
    p.add_argument("--steps", type=int, default=3000, help="step limit per episode (default 3000)")
    p.add_argument("--slowdown", action="store_true",
                   help="near sheep the expert slows to 0.3 r_a per step instead of stopping")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    sweep = p.add_argument_group("validation sweep (the expert over a grid of N and n)")
    sweep.add_argument("--sweep", metavar=DIR, default=None,
                       help="run the expert over the grid below and write validation.md, .png and .json to DIR")
    sweep.add_argument("--grid-sheep", type=int, nargs="+", default=[10, 20, 40, 60, 80],
                       help="flock sizes N of the sweep (default 10 20 40 60 80)")
    sweep.add_argument("--grid-fractions", type=float, nargs="+",
                       default=[0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0],
                       help="neighbour counts as fractions of N-1 (default 0.05 ... 1.0)")
    p.set_defaults(run=run)


def _world(args):
    from pydantic import ValidationError

    from sim.settings import WorldSettings

    n = args.neighbours if args.neighbours is not None else min(args.sheep - 1, args.sheep // 2 + 1)
    try:
        return WorldSettings(N=args.sheep, n=max(n, 0), expert_slowdown=args.slowdown)
    except ValidationError as err:
        first = err.errors()[0]
        field = ".".join(str(x) for x in first["loc"]) or "settings"
        raise UsageError(f"invalid world setting {field}: {first['msg']}") from None


def run(args) -> int:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.steps < 1:
        raise UsageError(f"--steps must be >= 1, got {args.steps}")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}", hint="episode k uses seed + k: start from 0 or above")
    if args.sweep:
        return _sweep(args)
    world = _world(args)
    from sim.episodes import run_controller

    summary, _ = run_controller(args.controller, world, args.episodes, args.seed, args.steps)
    out = summary.as_dict() | {"N": world.N, "n": world.n, "seed": args.seed}
    if args.json:
        print(json.dumps(out, sort_keys=True))
        return 0
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{args.controller} shepherd, N = {world.N}, n = {world.n}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for key in ("episodes", "successes", "success_rate", "mean_steps", "median_steps", "steps_limit", "seed"):
        value = out[key]
        table.add_row(key, "-" if value is None else (f"{value:.3g}" if isinstance(value, float) else str(value)))
    Console().print(table)
    return 0


def _sweep(args) -> int:
    import shlex
    import sys

    from rich.progress import Progress

    from curricdsl.commands.paths import output_directory
    from curricdsl.report import validation
    from sim.validation import sweep

    if any(N < 2 for N in args.grid_sheep):
        raise UsageError("--grid-sheep sizes must be >= 2 (a sweep needs at least one neighbour)")
    command = "curricc " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    output_directory(args.sweep)
    with Progress(transient=True, disable=args.quiet or not sys.stderr.isatty()) as bar:
        task = bar.add_task("expert over (N, n)", total=None)
        cells = sweep(args.grid_sheep, args.grid_fractions, args.episodes, args.seed, args.steps,
                      progress=lambda done, total: bar.update(task, completed=done, total=total))
    for path in validation.write(cells, output_directory(args.sweep), command, args.steps):
        print(f"wrote {path}")
    return 0
