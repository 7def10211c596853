"""`curricc fmt FILE... [--check]`: rewrite curricula in canonical form (or, with --check, say which are not)."""

from __future__ import annotations

import difflib
import sys

from curricdsl.commands.check import read
from curricdsl.diagnostics import render_all
from curricdsl.errors import EXIT_FAILURE, EXIT_OK, UsageError
from curricdsl.syntax import CurricSyntaxError, parse_bytes
from curricdsl.syntax.formatter import print_curriculum


def add_parser(sub) -> None:
    parser = sub.add_parser("fmt", help="format curricula canonically (idempotent; keeps comments)",
                            description="Rewrite .curric files in canonical form. With --check, change nothing "
                                        "and exit 1 if any file is not canonical.")
    parser.add_argument("files", nargs="+", metavar="FILE", help="a .curric file")
    parser.add_argument("--check", action="store_true", help="do not write; exit 1 when a file would change")
    parser.add_argument("--diff", action="store_true", help="with --check: print what would change")
    parser.set_defaults(run=run)


def run(args) -> int:
    status = EXIT_OK
    for path in args.files:
        data = read(path)
        try:
            curriculum = parse_bytes(data, path)
            text = data.decode("utf-8")
            formatted = print_curriculum(curriculum, text)
        except CurricSyntaxError as exc:
            print(render_all(exc.diagnostics, {path: data.decode("utf-8", errors="replace")}))
            status = EXIT_FAILURE
            continue
        if formatted == text:
            continue
        if args.check:
            print(f"{path}: not in canonical form (run `curricc fmt {path}`)", file=sys.stderr)
            if args.diff:
                sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), formatted.splitlines(True),
                                                           path, path + " (formatted)"))
            status = EXIT_FAILURE
            continue
        try:
            with open(path, "w", encoding="utf-8") as handle:
                handle.write(formatted)
        except OSError as exc:
            raise UsageError(f"{path}: cannot write it ({exc.strerror or exc})") from None
        print(f"formatted {path}", file=sys.stderr)
    return status
