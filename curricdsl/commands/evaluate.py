"""`curricc evaluate`: the formative and summative evaluation of a curriculum, resumable, with summary.json."""

from __future__ import annotations

import sys
from pathlib import Path

from curricdsl.commands.options import DIR, FILE, add_command, check_runs
from curricdsl.errors import EXIT_INTERRUPTED, UsageError

HELP = "formative and summative evaluation of a curriculum"


def add_common(p) -> None:
    """The flags of an evaluation, shared by `evaluate` and `run`."""
    p.add_argument("file", metavar=FILE, help="the .curric file")
    p.add_argument("--preset", default="quick", choices=("smoke", "quick", "paper"),
                   help="smoke: seconds, checks the pipeline; quick: minutes, to see every table and figure; "
                   "paper: the curriculum's own strategy (default quick)")
    p.add_argument("--runs", type=int, help="independent runs per trained row (default: the preset's)")
    p.add_argument("--out", default=None, metavar=DIR,
                   help="results directory (default ./curricc-results/<curriculum>)")
    p.add_argument("--executor", default="local", choices=("local", "dask"),
                   help="where runs execute: local, a process pool on this machine; dask, a Dask distributed "
                   "cluster (--scheduler, or a local cluster of --workers processes)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="with --executor dask: the scheduler, e.g. tcp://10.0.0.5:8786; its workers must see "
                   "the curriculum and --out at the same absolute paths (a shared filesystem)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes of the local pool (default: one per core when the runs are long, as the "
                   "paper preset's; else 1, with numba threads over all cores)")
    p.add_argument("--reuse", action="append", default=[], metavar=DIR,
                   help="another evaluation directory whose finished runs stand in for runs with the same "
                   "fingerprint (same kernels, settings, seed and code), copied instead of retrained; "
                   "give it more than once to search several")
    p.add_argument("--formative", action="store_true", help="only the formative evaluation")
    p.add_argument("--summative", action="store_true", help="only the summative evaluation (trains the "
                   "hierarchy's skills as well)")


def add_parser(sub) -> None:
    p = add_command(sub, "evaluate", HELP,
                    "Train every formative row and the summative variants, evaluate each run on held-out "
                    "episodes, and write DIR/summary.json. Finished runs are never redone: run the same command "
                    "again to resume.")
    add_common(p)
    p.set_defaults(run=run)


def resolve(args) -> tuple[Path, Path]:
    """The curriculum and the results directory, checked before any work."""
    from curricdsl.commands.paths import curriculum_file, existing_directory, output_directory

    path = curriculum_file(args.file)
    if args.runs is not None:
        check_runs(args.runs)  # its last seed is checked once the strategy is read (evaluation.evaluate)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.scheduler and args.executor != "dask":
        raise UsageError("--scheduler needs --executor dask", hint="add `--executor dask`")
    if args.scheduler:
        from curricdsl.evaluate.dask_executor import check_address

        check_address(args.scheduler)
        if args.workers is not None:
            raise UsageError("--workers does not apply beside --scheduler: the scheduler's own workers run the jobs",
                             hint="leave out --workers, or leave out --scheduler for a local cluster of --workers")
    for old in args.reuse:
        existing_directory(old, "an evaluation directory", "--reuse",
                           hint="name an evaluation directory (the --out of an earlier `curricc evaluate`)")
    out = output_directory(Path(args.out) if args.out else Path("curricc-results") / path.stem,
                           hint="choose another --out")
    return path, out


def evaluation(args, path: Path, out: Path) -> dict:
    """Run the evaluation the flags ask for (progress lines on stdout unless -q)."""
    from curricdsl.evaluate.evaluation import evaluate
    from curricdsl.interrupts import noting_interrupts

    both = not (args.formative or args.summative)
    log = (lambda *a, **k: None) if args.quiet else print
    with noting_interrupts():  # the runs of a one-worker evaluation train in this process
        return evaluate(path, out, args.preset, args.runs, formative=both or args.formative,
                        summative=both or args.summative, workers=args.workers, log=log,
                        reuse=tuple(Path(d) for d in args.reuse), executor=args.executor,
                        scheduler=args.scheduler)


def interrupted(out: Path) -> int:
    """A Ctrl-C of an evaluation (`evaluate` or `run`): what is kept, and how to go on."""
    print(f"interrupted: finished runs and every run's last generation are kept in {out}; run the same "
          "command again to resume", file=sys.stderr)
    return EXIT_INTERRUPTED


def run(args) -> int:
    from curricdsl.evaluate.table import print_summary

    path, out = resolve(args)
    try:
        summary = evaluation(args, path, out)
    except KeyboardInterrupt:
        return interrupted(out)
    print_summary(summary)
    print(f"wrote {out / 'summary.json'}")
    failed = [o for o in summary["outcomes"] if o["status"] == "failed"]
    damaged = [o for o in failed if o.get("damaged")]
    for o in damaged:  # (-q or not: the command's error)
        print(f"curricc evaluate: error: {o['job']}: {o['error']}", file=sys.stderr)
    if damaged:
        return 2
    return 1 if failed else 0
