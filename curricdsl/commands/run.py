"""`curricc run`: compile, evaluate and report in one go (the README's main job)."""

from __future__ import annotations

import sys
import time

from curricdsl.commands.evaluate import add_common, evaluation, interrupted, resolve
from curricdsl.commands.options import add_command, status
from curricdsl.commands.report import add_report_flags, write_report

HELP = "compile, evaluate and report a curriculum in one go"


def add_parser(sub) -> None:
    p = add_command(sub, "run", HELP,
                    "Check and compile the curriculum, run its formative and summative evaluation (resumable: "
                    "run it again to continue), then build the report from the results. Takes the flags of "
                    "`evaluate` and of `report`. With --preset quick this takes a few minutes on a 2-core "
                    "machine.")
    add_common(p)
    add_report_flags(p)
    p.set_defaults(run=run)


def run(args) -> int:
    path, out = resolve(args)
    from curricdsl.commands.report import report_file
    from curricdsl.compiler import build

    report_file(args, out)  # a bad -o is refused now, not after the training
    from curricdsl.evaluate.table import print_summary

    t0 = time.perf_counter()
    compiled = build(path)  # errors in the curriculum stop here, before any training
    status(args, f"compiled {path} -> {compiled.module_path} ({time.perf_counter() - t0:.1f} s)", sys.stdout)
    try:
        summary = evaluation(args, path, out)
    except KeyboardInterrupt:
        return interrupted(out)
    print_summary(summary)
    written = write_report(args, out)
    print(f"wrote {out / 'summary.json'}")
    print(f"wrote {written.html} and {written.markdown} ({time.perf_counter() - t0:.0f} s in all)")
    failed = [o for o in summary["outcomes"] if o["status"] == "failed"]
    if failed:
        print(f"{len(failed)} run(s) failed; the report shows them as missing", flush=True)
    return 2 if any(o.get("damaged") for o in failed) else 1 if failed else 0  # a damaged run store: cli.md
