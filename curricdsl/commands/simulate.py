"""`curricc simulate`: episodes of a hand-written controller (Strömbom's expert or a random walker)."""

from __future__ import annotations

import json

from curricdsl.commands.options import DIR, add_command, must_be
from curricdsl.errors import UsageError
from curricdsl.schema import MAX_SEED

HELP = "run a hand-written shepherd in the Strömbom world and report its success"
SHEEP = 40
GRID_SHEEP = (10, 20, 40, 60, 80)
GRID_FRACTIONS = (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.75, 1.0)
ONE_RUN_FLAGS = {"controller": "--controller", "sheep": "--sheep", "neighbours": "--neighbours",
                 "slowdown": "--slowdown", "json": "--json"}
SWEEP_FLAGS = {"grid_sheep": "--grid-sheep", "grid_fractions": "--grid-fractions"}
# Which flag of this command sets which world setting, to name it when the setting is refused.
WORLD_FLAGS = {"N": "--sheep", "n": "--neighbours"}


def add_parser(sub) -> None:
    p = add_command(
        sub, "simulate", HELP,
        "Run seeded episodes of a hand-written controller from sheep scattered in the upper-right "
        "quarter of the field to the goal at the origin; report the success rate and completion steps.",
    )
    # The flags of one run default to None, so that a sweep can tell them given (and refuse them) from unset.
    p.add_argument("--controller", choices=("strombom", "random"), default=None,
                   help="strombom: the expert heuristic; random: a random walker (default: strombom)")
    p.add_argument("--sheep", "-N", type=int, default=None, help=f"number of sheep N (default {SHEEP})")
    p.add_argument("--neighbours", "-n", type=int, default=None,
                   help="nearest neighbours n in a sheep's LCM (default: N // 2 + 1, i.e. > 0.53 N for N > 2)")
    p.add_argument("--episodes", type=int, default=20, help="episodes to run (default 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode; episode k uses seed + k")
    p.add_argument("--steps", type=int, default=3000, help="step limit per episode (default 3000)")
    p.add_argument("--slowdown", action="store_true", default=None,
                   help="near sheep the expert slows to 0.3 r_a per step instead of stopping")
    p.add_argument("--json", action="store_true", default=None, help="print one JSON object instead of a table")
    sweep = p.add_argument_group("validation sweep (the expert over a grid of N and n)")
    sweep.add_argument("--sweep", metavar=DIR, default=None,
                       help="run the expert over the grid below and write validation.md, .png and .json to DIR")
    sweep.add_argument("--grid-sheep", type=int, nargs="+", default=None,
                       help="flock sizes N of the sweep (default " + " ".join(map(str, GRID_SHEEP)) + ")")
    sweep.add_argument("--grid-fractions", type=float, nargs="+", default=None,
                       help="neighbour counts as fractions of N-1, each in (0, 1] (default 0.05 ... 1.0)")
    p.set_defaults(run=run)


def _world(args):
    from pydantic import ValidationError

    from sim.settings import WorldSettings

    N = SHEEP if args.sheep is None else args.sheep
    n = args.neighbours if args.neighbours is not None else min(N - 1, N // 2 + 1)
    try:
        return WorldSettings(N=N, n=n, expert_slowdown=bool(args.slowdown))
    except ValidationError as err:
        raise UsageError(_world_error(err.errors()[0], N, n)) from None


def _world_error(error: dict, N: int, n: int) -> str:
    """A refused world setting in this command's terms: the flag, its value and its bound (not pydantic's text)."""
    field = error["loc"][0] if error["loc"] else None
    if field not in WORLD_FLAGS:  # a rule between settings: n < N
        return f"--neighbours {n} must be below --sheep {N} (a sheep's neighbours are the other N - 1 sheep)"
    return f"{WORLD_FLAGS[field]} {error['input']}: {must_be(error)}"


def _refuse_flags_of_the_other_mode(args) -> None:
    """A flag of the other mode would be ignored without a word: a sweep runs the expert on its own grid."""
    sweeping = args.sweep is not None
    for dest, flag in (ONE_RUN_FLAGS if sweeping else SWEEP_FLAGS).items():
        if getattr(args, dest) is not None:
            raise UsageError(
                f"{flag} does not apply {'to a sweep' if sweeping else 'without --sweep DIR'}",
                hint="a sweep runs the expert over --grid-sheep and --grid-fractions and writes its figures to DIR"
                if sweeping else "add --sweep DIR to run the expert over a grid of N and n",
            )


def run(args) -> int:
    if args.episodes < 1:
        raise UsageError(f"--episodes must be >= 1, got {args.episodes}")
    if args.steps < 1:
        raise UsageError(f"--steps must be >= 1, got {args.steps}")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}", hint="episode k uses seed + k: start from 0 or above")
    if args.seed + args.episodes - 1 > MAX_SEED:
        raise UsageError(f"--seed {args.seed}: the last episode would have seed {args.seed + args.episodes - 1}, "
                         f"above {MAX_SEED}", hint=f"episode k uses seed + k: start at {MAX_SEED - args.episodes + 1} or below")
    _refuse_flags_of_the_other_mode(args)
    if args.sweep is not None:
        return _sweep(args)
    world = _world(args)
    from sim.episodes import run_controller

    controller = args.controller or "strombom"
    summary, _ = run_controller(controller, world, args.episodes, args.seed, args.steps)
    out = summary.as_dict() | {"N": world.N, "n": world.n, "seed": args.seed}
    if args.json:
        print(json.dumps(out, sort_keys=True))
        return 0
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{controller} shepherd, N = {world.N}, n = {world.n}")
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

    from curricdsl.commands.counts import max_sheep
    from curricdsl.commands.paths import output_directory
    from curricdsl.report import validation
    from sim.validation import sweep

    sizes = args.grid_sheep or list(GRID_SHEEP)
    fractions = args.grid_fractions or list(GRID_FRACTIONS)
    if any(N < 2 for N in sizes):
        raise UsageError("--grid-sheep sizes must be >= 2 (a sweep needs at least one neighbour)")
    most = max_sheep()
    if any(N > most for N in sizes):
        raise UsageError(f"--grid-sheep sizes must be at most {most}, got {max(sizes)}")
    outside = [f for f in fractions if not 0 < f <= 1]  # round(f (N-1)) is clipped to 1..N-1 without a word
    if outside:
        raise UsageError(f"--grid-fractions {outside[0]:g}: each must be above 0 and at most 1",
                         hint="a fraction f gives n = round(f (N - 1)) neighbours of the N - 1 others")
    command = "curricc " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    output_directory(args.sweep)
    with Progress(transient=True, disable=args.quiet or not sys.stderr.isatty()) as bar:
        task = bar.add_task("expert over (N, n)", total=None)
        cells = sweep(sizes, fractions, args.episodes, args.seed, args.steps,
                      progress=lambda done, total: bar.update(task, completed=done, total=total))
    for path in validation.write(cells, output_directory(args.sweep), command, args.steps):
        print(f"wrote {path}")
    return 0
