"""`curricc report`: the HTML page and the Markdown twin of an evaluation directory, from its run store alone."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from curricdsl.commands.options import DIR, FILE, add_command

HELP = "HTML and Markdown report of an evaluation directory"
REPORT_FILES = (".md", ".png", ".gif")  # what the report writes in DIR/report beside report.html


def add_report_flags(p) -> None:
    """The flags of a report, shared by `report` and `run`."""
    p.add_argument("-o", "--output", default=None, metavar=FILE,
                   help="the HTML file (default DIR/report/report.html)")
    p.add_argument("--no-animation", action="store_true",
                   help="show the recorded generations as a still figure only, without the GIF (faster)")


def add_parser(sub) -> None:
    p = add_command(sub, "report", HELP,
                    "Build a self-contained HTML page (figures embedded) and a Markdown twin "
                    "(DIR/report/report.md beside its PNG and GIF files) from the results of `curricc "
                    "evaluate`, without re-running anything. Missing runs are shown as missing.")
    p.add_argument("dir", metavar=DIR, help="the evaluation directory (holds summary.json)")
    add_report_flags(p)
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes that build the rows' sections, side by side (default: one per core, at most "
                        "4; 1 builds them in this process); the report is the same whatever N")
    p.set_defaults(run=run)


def report_file(args, directory: Path) -> Path | None:
    """The -o of a report, checked before any work (`run` checks it before it trains): a file that can be
    written, not `-` (the page's figures are written beside it), not one of the evaluation's own files, and
    not one of the report's own: report.md or a figure beside it (the page would take its place)."""
    from curricdsl.commands.paths import output_file
    from curricdsl.errors import UsageError

    if not args.output:
        return None
    if args.output == "-":
        raise UsageError("-o -: the report cannot go to stdout: its figures are written beside the page",
                         hint="name an HTML file, or leave -o out for DIR/report/report.html")
    html = output_file(args.output)
    inside = Path(os.path.abspath(html)).parent
    evaluation, pages = Path(os.path.abspath(directory)), Path(os.path.abspath(directory / "report"))
    if html.exists() and evaluation in (inside, *inside.parents) and pages not in (inside, *inside.parents):
        raise UsageError(f"{args.output}: is a file of the evaluation {directory}; writing there would replace it",
                         hint="name a file outside it, or leave -o out for DIR/report/report.html")
    if inside == pages and html.suffix.lower() in REPORT_FILES:
        raise UsageError(f"{args.output}: is where the report writes its Markdown and figures "
                         f"({', '.join(sorted(REPORT_FILES))} in {directory / 'report'}); the page would replace one",
                         hint="name an .html file, or leave -o out for DIR/report/report.html")
    return html


def write_report(args, directory: Path):
    """Build the report of `directory` as the flags ask (progress lines on stderr unless -q)."""
    from curricdsl.report.build import report

    def log(message: str) -> None:
        if not args.quiet:
            print(f"report: {message}", file=sys.stderr, flush=True)

    from curricdsl.commands.paths import output_directory
    from curricdsl.errors import UsageError

    workers = getattr(args, "workers", None)  # `run` shares its training's --workers
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    output_directory(directory / "report", hint="copy the evaluation directory somewhere writable and report "
                     "the copy")  # where the figures go, -o or not: refused now, not after the work
    html = report_file(args, directory)
    from curricdsl import locks

    # not while an evaluation writes there: the page would mix runs of before and after (curricdsl/locks.py)
    with locks.reading(directory, hint=f"wait for it to end, then run `curricc report {directory}` again"):
        # OSError: a usage error (cli)
        return report(directory, html, log=log, animate=not args.no_animation, workers=workers)


def run(args) -> int:
    from curricdsl.commands.paths import existing_directory

    written = write_report(args, existing_directory(args.dir, "an evaluation directory",
                                                      hint="name the --out of a `curricc evaluate` or `run`"))
    print(f"wrote {written.html}")
    print(f"wrote {written.markdown} and {len(written.files)} figures beside it")
    if written.missing:
        print(f"{written.missing} piece(s) shown as missing (see the report)")
    for damaged in written.damaged:  # the report is written all the same: these runs are shown as unreadable
        print(f"curricc report: warning: {damaged}", file=sys.stderr)
    return 0
