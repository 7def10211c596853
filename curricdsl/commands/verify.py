"""`curricc verify DIR`: replay every run of an evaluation from its networks and seeds, retrain a sample, and
compare everything with what the directory holds; exit 1 on any difference, naming it."""

from __future__ import annotations

import sys
from pathlib import Path

from curricdsl.commands.options import DIR, add_command
from curricdsl.errors import EXIT_FAILURE, EXIT_OK

HELP = "check an evaluation directory against its networks and seeds"


def add_parser(sub) -> None:
    p = add_command(sub, "verify", HELP,
                    "Replay every run's held-out episodes from its best network and seeds and compare them with "
                    "run.json, the stored episode files, the summative files and summary.json (its diagnoses too); "
                    "retrain K sampled runs and compare them bit for bit. Exit 0 when everything agrees, 1 on any "
                    "difference (each named), 2 when DIR is not an evaluation.")
    p.add_argument("dir", metavar=DIR, help="the evaluation directory (holds summary.json)")
    p.add_argument("--retrain", type=int, default=1, metavar="K",
                   help="runs to retrain from nothing and compare bit for bit (default 1; 0: replays only)")
    p.add_argument("--sample-seed", type=int, default=0, metavar="S",
                   help="seed of the sample of runs retrained (default 0)")
    p.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.errors import UsageError
    from curricdsl.evaluate.verify import verify

    if args.retrain < 0:
        raise UsageError(f"--retrain {args.retrain}: the number of runs to retrain cannot be negative")

    def log(message: str) -> None:
        if not args.quiet:
            print(f"verify: {message}", file=sys.stderr, flush=True)

    done = verify(Path(args.dir), args.retrain, args.sample_seed, log)
    for note in done.notes:
        print(f"note: {note}")
    for difference in done.differences:
        print(f"difference: {difference}")
    retrained = f"{len(done.retrained)} run(s) retrained ({', '.join(done.retrained)})" if done.retrained else \
        "nothing retrained"
    print(f"{args.dir}: {done.replayed} runs and summative seeds replayed, {done.compared} results compared, "
          f"{retrained}: " + (f"{len(done.differences)} difference(s)" if done.differences else "no difference"))
    return EXIT_FAILURE if done.differences else EXIT_OK
