"""`curricc check FILE... [--format text|json]`: parse and check curricula, print every problem found."""

from __future__ import annotations

import sys

from curricdsl.check import check as check_curriculum
from curricdsl.diagnostics import render_all, to_json
from curricdsl.errors import EXIT_FAILURE, EXIT_OK, UsageError
from curricdsl.syntax import CurricSyntaxError, parse_bytes


def add_parser(sub) -> None:
    parser = sub.add_parser("check", help="check curricula: syntax, names, types, method, values",
                            description="Parse and check .curric files; exit 0 when clean (warnings allowed), "
                                        "1 when there are errors, 2 when a file cannot be read.")
    parser.add_argument("files", nargs="+", metavar="FILE", help="a .curric file")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text for people (default), json for editors: a list of diagnostics")
    parser.add_argument("--colour", "--color", choices=("auto", "always", "never"), default="auto",
                        help="colour the text output (auto: only on a terminal)")
    parser.set_defaults(run=run)


def read(path: str) -> bytes:
    """The bytes of a file, or a UsageError (exit 2) saying why it cannot be read."""
    try:
        with open(path, "rb") as handle:
            return handle.read()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"{path}: is a directory, not a .curric file") from None
    except OSError as exc:
        raise UsageError(f"{path}: cannot read it ({exc.strerror or exc})") from None


def diagnose(path: str, data: bytes) -> list:
    try:
        curriculum = parse_bytes(data, path)
    except CurricSyntaxError as exc:
        return exc.diagnostics
    return check_curriculum(curriculum)


def run(args) -> int:
    found, sources = [], {}
    for path in args.files:
        data = read(path)
        sources[path] = data.decode("utf-8", errors="replace")
        found.extend(diagnose(path, data))
    if args.format == "json":
        print(to_json(found))
    else:
        colour = args.colour == "always" or (args.colour == "auto" and sys.stdout.isatty())
        if found:
            print(render_all(found, sources, colour=colour))
        errors = sum(d.is_error for d in found)
        warnings = len(found) - errors
        files = len(args.files)
        print(f"{files} file{'s' * (files != 1)} checked: {errors} error{'s' * (errors != 1)}, "
              f"{warnings} warning{'s' * (warnings != 1)}", file=sys.stderr)
    return EXIT_FAILURE if any(d.is_error for d in found) else EXIT_OK
