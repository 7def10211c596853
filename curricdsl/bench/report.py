"""`curricc bench report DIR`: the report of an evaluation built in this process and by N forked workers, timed
in one run, with the check that both write the same page."""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from curricdsl.commands.counts import count

DESCRIPTION = ("seconds to build the report of an evaluation directory in one process and with N workers "
               "(the rows' sections side by side), the ratio, and whether both pages are the same bytes")


def add_arguments(parser) -> None:
    parser.add_argument("dir", metavar="DIR", help="an evaluation directory (written by `curricc evaluate` or `run`)")
    parser.add_argument("--workers", type=count(), default=None, metavar="N",
                        help="workers of the parallel build (default: one per core, at most 4)")
    parser.add_argument("--no-animation", action="store_true", help="build both without the GIFs")


def _timed_report(source: Path, scratch: Path, workers: int, animate: bool) -> tuple[float, bytes]:
    """Seconds of one report of a copy of `source` (its own report left alone), and the page's bytes."""
    from curricdsl.report.build import report

    copy = scratch / f"workers-{workers}"
    shutil.copytree(source, copy, ignore=shutil.ignore_patterns("report"))
    t0 = time.perf_counter()
    written = report(copy, animate=animate, workers=workers)
    return time.perf_counter() - t0, written.html.read_bytes()


def run(args) -> dict:
    from curricdsl.errors import UsageError
    from curricdsl.report.parallel import default_workers

    source = Path(args.dir)
    if not (source / "summary.json").is_file():
        from curricdsl.evaluate.unfinished import is_unfinished, unfinished

        if is_unfinished(source):
            raise unfinished(source, "bench report")
        raise UsageError(f"{source} is not an evaluation directory (no summary.json)",
                         hint="name the --out of a `curricc evaluate` or `run`")
    workers = default_workers() if args.workers is None else args.workers
    if workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    with tempfile.TemporaryDirectory() as tmp:
        one, page_one = _timed_report(source, Path(tmp), 1, not args.no_animation)
        many, page_many = _timed_report(source, Path(tmp), workers, not args.no_animation)
    figures = {"dir": str(source), "workers": workers, "seconds_one_process": one, "seconds_workers": many,
               "speedup": one / many if many else None, "same_page": page_one == page_many,
               "page_bytes": len(page_one)}
    if not args.json:
        _print(figures)
    return figures


def _print(figures: dict) -> None:
    from rich.console import Console

    Console().print(
        f"report of {figures['dir']}: {figures['seconds_one_process']:.1f} s in one process, "
        f"{figures['seconds_workers']:.1f} s with {figures['workers']} workers: {figures['speedup']:.2f}x; "
        f"the same page ({figures['page_bytes']:,} bytes): {'yes' if figures['same_page'] else 'NO'}")
