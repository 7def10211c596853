"""`curricc run`: compile, evaluate and report in one go (the README's main job)."""

from __future__ import annotations

import time
from pathlib import Path

from curricdsl.commands.evaluate import add_common, resolve


def add_parser(sub) -> None:
    p = sub.add_parser("run", help="compile, evaluate and report a curriculum in one go",
                       description="Check and compile the curriculum, run its formative and summative evaluation "
                       "(resumable: run it again to continue), then build the report from the results. With "
                       "--preset quick this takes a few minutes on a 2-core machine.")
    add_common(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.compiler import build
    from curricdsl.evaluate.evaluation import evaluate
    from curricdsl.evaluate.table import print_summary
    from curricdsl.report.build import report

    path, out = resolve(args)
    t0 = time.perf_counter()
    compiled = build(path)  # errors in the curriculum stop here, before any training
    print(f"compiled {path} -> {compiled.module_path} ({time.perf_counter() - t0:.1f} s)")
    summary = evaluate(path, out, args.preset, args.runs, workers=args.workers or 1,
                       reuse=tuple(Path(d) for d in args.reuse), executor=args.executor,
                       scheduler=args.scheduler)
    print_summary(summary)
    written = report(out)
    print(f"wrote {out / 'summary.json'}")
    print(f"wrote {written.html} and {written.markdown} ({time.perf_counter() - t0:.0f} s in all)")
    failed = [o for o in summary["outcomes"] if o["status"] == "failed"]
    if failed:
        print(f"{len(failed)} run(s) failed; the report shows them as missing", flush=True)
    return 1 if failed else 0
