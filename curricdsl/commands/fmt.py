"""`curricc fmt FILE... [--check] [--diff]`: rewrite curricula in canonical form (or, with --check or --diff, say
which are not); `-` formats standard input to standard output."""

from __future__ import annotations

import difflib
import errno
import os
import stat
import sys

from curricdsl.commands.options import FILE, add_command, status, use_colour
from curricdsl.errors import EXIT_FAILURE, EXIT_OK, UsageError

HELP = "format curricula canonically (idempotent; keeps comments)"


def add_parser(sub) -> None:
    parser = add_command(sub, "fmt", HELP,
                         "Rewrite .curric files in canonical form. With --check, change nothing and exit 1 if any "
                         "file is not canonical; --diff also prints what would change. `-` reads standard input "
                         "and prints the canonical text. Every file is tried; the exit status is the worst of them.")
    parser.add_argument("files", nargs="+", metavar=FILE, help="a .curric file, or - for standard input")
    parser.add_argument("--check", action="store_true", help="do not write; exit 1 when a file would change")
    # --diff alone used to rewrite the file and print nothing: a preview must not write (black's --diff neither)
    parser.add_argument("--diff", action="store_true",
                        help="do not write; print what would change and exit 1 when a file would change")
    parser.set_defaults(run=run)


def formatted(data: bytes, path: str) -> str:
    """The canonical text of a curriculum's bytes; CurricSyntaxError when it does not parse (E009 when it is
    not UTF-8: a file in another encoding is never written back as UTF-8). Lines end in "\\n"; a UTF-8
    byte-order mark stays, since editors on Windows tell "UTF-8 with BOM" apart from "UTF-8"."""
    from curricdsl.span import BOM
    from curricdsl.syntax import parse_bytes
    from curricdsl.syntax.formatter import print_curriculum

    curriculum = parse_bytes(data, path)
    text = data.decode("utf-8")
    return (BOM if text.startswith(BOM) else "") + print_curriculum(curriculum, text)


def run(args) -> int:
    worst = EXIT_OK
    for path in args.files:
        try:
            worst = max(worst, _one(args, path))
        except UsageError as err:  # unreadable or unwritable: say so, go on with the others
            print(f"curricc fmt: error: {err.message}" + (f"\n  hint: {err.hint}" if err.hint else ""),
                  file=sys.stderr)
            worst = max(worst, err.exit_code)
    return worst


def _one(args, path: str) -> int:
    from curricdsl.commands.paths import read
    from curricdsl.diagnostics import render_all
    from curricdsl.files import write_atomic
    from curricdsl.syntax import CurricSyntaxError
    from curricdsl.syntax.decode import shown_text

    stdin = path == "-"
    data = sys.stdin.buffer.read() if stdin else read(path)
    path = "<stdin>" if stdin else path
    try:
        canonical = formatted(data, path)  # first: it refuses what is not UTF-8 text with E009 and its place
        text = data.decode("utf-8")
    except CurricSyntaxError as exc:
        print(render_all(exc.diagnostics, {path: shown_text(data)}, colour=use_colour(args)))
        return EXIT_FAILURE
    if stdin and not (args.check or args.diff):
        sys.stdout.write(canonical)  # a filter, as editors call formatters
        return EXIT_OK
    if canonical == text:
        return EXIT_OK
    if args.check or args.diff:
        print(f"{path}: not in canonical form (run `curricc fmt {'-' if stdin else path}`)", file=sys.stderr)
        if args.diff:
            sys.stdout.writelines(difflib.unified_diff(text.splitlines(True), canonical.splitlines(True),
                                                       path, path + " (formatted)"))
        return EXIT_FAILURE
    try:
        target = os.path.realpath(path)  # through a symlink to the file itself, keeping its permissions
        mode = os.stat(target).st_mode
        write_atomic(target, canonical)
        os.chmod(target, stat.S_IMODE(mode))
    except OSError as exc:  # write_atomic left the file as it was
        from curricdsl.commands.paths import write_hint

        hint = write_hint(exc) if exc.errno != errno.EROFS else \
            f"the file system is mounted read-only: `curricc fmt - < {path}` prints the canonical text instead"
        raise UsageError(f"{path}: cannot write it ({exc.strerror or exc}); the file is unchanged",
                         hint=hint) from None
    status(args, f"formatted {path}")
    return EXIT_OK
