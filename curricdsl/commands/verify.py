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
    p.add_argument("--restamp", action="store_true",
                   help="when nothing differs, give every finished run the fingerprint of the code now, so that "
                   "`evaluate --reuse` uses them after a change of code that keeps their numbers (needs --retrain "
                   ">= 1: only runs the code now has remade bit for bit vouch for it)")
    p.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.errors import UsageError
    from curricdsl.evaluate.verify import verify

    if args.retrain < 0:
        raise UsageError(f"--retrain {args.retrain}: the number of runs to retrain cannot be negative")
    if args.restamp and args.retrain < 1:
        raise UsageError("--restamp needs at least one run retrained", hint="drop --retrain 0, or give --retrain K")

    def log(message: str) -> None:
        if not args.quiet:
            print(f"verify: {message}", file=sys.stderr, flush=True)

    from curricdsl.commands.paths import existing_directory

    directory = existing_directory(args.dir, "an evaluation directory",  # a file: not "summary.json: not a directory"
                                   hint="name the --out of a `curricc evaluate` or `run`")
    from curricdsl import locks

    again = f"wait for it to end, then run `curricc verify {args.dir}{' --restamp' if args.restamp else ''}` again"
    # shared: no evaluation may rewrite the directory while it is compared (curricdsl/locks.py)
    with locks.reading(directory, hint=again):
        done = verify(directory, args.retrain, args.sample_seed, log)
    for note in done.notes:
        print(f"note: {note}")
    for difference in done.differences:
        print(f"difference: {difference}")
    retrained = f"{len(done.retrained)} run(s) retrained ({', '.join(done.retrained)})" if done.retrained else \
        "nothing retrained"
    print(f"{args.dir}: {done.replayed} runs and summative seeds replayed, {done.compared} results compared, "
          f"{retrained}: " + (f"{len(done.differences)} difference(s)" if done.differences else "no difference"))
    if done.differences:
        if args.restamp:
            print("nothing restamped: the directory differs from what the code now makes")
        return EXIT_FAILURE
    if args.restamp:
        from curricdsl.evaluate.restamp import restamp

        with locks.writing(directory, "curricc verify --restamp", hint=again):  # it rewrites run.json files
            changed = restamp(Path(args.dir))
        print(f"restamped {len(changed)} run(s) with the fingerprint of the code now" +
              (f" ({', '.join(changed[:5])}{', ...' if len(changed) > 5 else ''})" if changed else ""))
    return EXIT_OK
