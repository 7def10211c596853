"""`curricc evaluate`: the formative and summative evaluation of a curriculum, resumable, with summary.json."""

from __future__ import annotations

from pathlib import Path

import sys

from curricdsl.errors import EXIT_INTERRUPTED, UsageError


def add_common(p) -> None:
    p.add_argument("file", help="the .curric file")
    p.add_argument("--preset", default="quick", choices=("smoke", "quick", "paper"),
                   help="smoke: seconds, checks the pipeline; quick: minutes, to see every table and figure; "
                   "paper: the curriculum's own strategy (default quick)")
    p.add_argument("--runs", type=int, help="independent runs per trained row (default: the preset's)")
    p.add_argument("--out", default=None, help="results directory (default ./curricc-results/<curriculum>)")
    p.add_argument("--executor", default="local", choices=("local", "dask"),
                   help="where runs execute: local, a process pool on this machine; dask, a Dask distributed "
                   "cluster (--scheduler, or a local cluster of --workers processes)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="with --executor dask: the scheduler, e.g. tcp://10.0.0.5:8786; its workers must see "
                   "the curriculum and --out at the same absolute paths (a shared filesystem)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes of the local pool (default: 1, numba threads over all cores)")
    p.add_argument("--reuse", action="append", default=[], metavar="DIR",
                   help="another evaluation directory whose finished runs stand in for runs with the same "
                   "fingerprint (same kernels, settings, seed and code), copied instead of retrained; "
                   "give it more than once to search several")


def add_parser(sub) -> None:
    p = sub.add_parser("evaluate", help="formative and summative evaluation of a curriculum",
                       description="Train every formative row and the summative variants, evaluate each run on "
                       "held-out episodes, and write DIR/summary.json. Finished runs are never redone: run the "
                       "same command again to resume.")
    add_common(p)
    p.add_argument("--formative", action="store_true", help="only the formative evaluation")
    p.add_argument("--summative", action="store_true", help="only the summative evaluation (trains the "
                   "hierarchy's skills as well)")
    p.set_defaults(run=run)


def resolve(args) -> tuple[Path, Path]:
    path = Path(args.file)
    if not path.is_file():
        raise UsageError(f"cannot read {args.file}: no such file")
    if args.runs is not None and args.runs < 1:
        raise UsageError(f"--runs must be >= 1, got {args.runs}")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be >= 1, got {args.workers}")
    if args.scheduler and args.executor != "dask":
        raise UsageError("--scheduler needs --executor dask", hint="add `--executor dask`")
    out = Path(args.out) if args.out else Path("curricc-results") / path.stem
    return path, out


def run(args) -> int:
    from curricdsl.evaluate.evaluation import evaluate
    from curricdsl.evaluate.table import print_summary

    path, out = resolve(args)
    both = not (args.formative or args.summative)
    try:
        summary = evaluate(path, out, args.preset, args.runs, formative=both or args.formative,
                           summative=both or args.summative, workers=args.workers or 1,
                           reuse=tuple(Path(d) for d in args.reuse), executor=args.executor,
                           scheduler=args.scheduler)
    except KeyboardInterrupt:
        print(f"interrupted: finished runs and every run's last generation are kept in {out}; run the same "
              "command again to resume", file=sys.stderr)
        return EXIT_INTERRUPTED
    print_summary(summary)
    print(f"wrote {out / 'summary.json'}")
    failed = [o for o in summary["outcomes"] if o["status"] == "failed"]
    return 1 if failed else 0
