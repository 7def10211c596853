"""`curricc report`: the HTML page and the Markdown twin of an evaluation directory, from its run store alone."""

from __future__ import annotations

import sys
from pathlib import Path

from curricdsl.errors import UsageError


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="HTML and Markdown report of an evaluation directory",
                       description="Build a self-contained HTML page (figures embedded) and a Markdown twin "
                       "(DIR/report/report.md beside its PNG and GIF files) from the results of `curricc "
                       "evaluate`, without re-running anything. Missing runs are shown as missing.")
    p.add_argument("dir", help="the evaluation directory (holds summary.json)")
    p.add_argument("-o", "--output", default=None, help="the HTML file (default DIR/report/report.html)")
    p.add_argument("--no-animation", action="store_true",
                   help="show the recorded generations as a still figure only, without the GIF (faster)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args) -> int:
    from curricdsl.report.build import report

    def log(message: str) -> None:
        if not args.quiet:
            print(f"report: {message}", file=sys.stderr, flush=True)

    try:
        written = report(Path(args.dir), Path(args.output) if args.output else None, log=log,
                         animate=not args.no_animation)
    except OSError as err:  # an unwritable -o or report directory
        raise UsageError(f"cannot write {err.filename or 'the report'}: {err.strerror or err}") from None
    print(f"wrote {written.html}")
    print(f"wrote {written.markdown} and {len(written.files)} figures beside it")
    if written.missing:
        print(f"{written.missing} piece(s) shown as missing (see the report)")
    return 0
