"""`curricc report`: the HTML page and the Markdown twin of an evaluation directory, from its run store alone."""

from __future__ import annotations

import sys
from pathlib import Path

from curricdsl.commands.options import DIR, FILE, add_command

HELP = "HTML and Markdown report of an evaluation directory"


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


def write_report(args, directory: Path):
    """Build the report of `directory` as the flags ask (progress lines on stderr unless -q)."""
    from curricdsl.commands.paths import output_file
    from curricdsl.report.build import report

    def log(message: str) -> None:
        if not args.quiet:
            print(f"report: {message}", file=sys.stderr, flush=True)

    from curricdsl.errors import UsageError

    workers = getattr(args, "workers", None)  # `run` shares its training's --workers
    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}")
    html = output_file(args.output) if args.output else None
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
