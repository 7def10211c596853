"""`curricc check FILE... [--format text|json]`: parse and check curricula, print every problem found."""

from __future__ import annotations

import sys

from curricdsl.commands.options import FILE, add_command, status, use_colour
from curricdsl.errors import EXIT_FAILURE, EXIT_OK, UsageError

HELP = "check curricula: syntax, names, types, method, values"


def add_parser(sub) -> None:
    parser = add_command(sub, "check", HELP,
                         "Parse and check .curric files, every one of them; exit 0 when all are clean (warnings "
                         "allowed), 1 when one has errors, 2 when one cannot be read (the worst of the files).")
    parser.add_argument("files", nargs="+", metavar=FILE, help="a .curric file")
    parser.add_argument("--format", choices=("text", "json"), default="text",
                        help="text for people (default), json for editors: a list of diagnostics")
    parser.set_defaults(run=run)


def diagnose(path: str, data: bytes) -> list:
    """Every diagnostic of one file's bytes: its syntax errors, or the checker's findings."""
    from curricdsl.check import check as check_curriculum
    from curricdsl.syntax import CurricSyntaxError, parse_bytes

    try:
        curriculum = parse_bytes(data, path)
    except CurricSyntaxError as exc:
        return exc.diagnostics
    return check_curriculum(curriculum)


def run(args) -> int:
    from curricdsl.commands.paths import read
    from curricdsl.diagnostics import render_all, to_json
    from curricdsl.syntax.decode import shown_text

    found, sources, worst = [], {}, EXIT_OK
    for path in args.files:  # an unreadable file is told at once; the others are still checked
        try:
            data = read(path)
        except UsageError as err:
            print(f"curricc check: error: {err.message}", file=sys.stderr)
            worst = max(worst, err.exit_code)
            continue
        sources[path] = shown_text(data)
        found.extend(diagnose(path, data))
    if args.format == "json":
        print(to_json(found))
    elif sources:  # nothing read: the one-line errors above said it all
        if found:
            print(render_all(found, sources, colour=use_colour(args)))
        errors = sum(d.is_error for d in found)
        warnings = len(found) - errors
        files = len(sources)
        unread = len(args.files) - files
        status(args, f"{files} file{'s' * (files != 1)} checked: {errors} error{'s' * (errors != 1)}, "
                     f"{warnings} warning{'s' * (warnings != 1)}"
                     + (f"; {unread} could not be read" if unread else ""))
    return max(worst, EXIT_FAILURE if any(d.is_error for d in found) else EXIT_OK)
