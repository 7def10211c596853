"""The `curricc` command: dispatches to one module per subcommand under curricdsl.commands."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from curricdsl import __version__
from curricdsl.errors import EXIT_INTERRUPTED, EXIT_USAGE, CurricError

# Each name is a module curricdsl.commands.<name> with `add_parser(subparsers)` and `run(args) -> int`.
# Listed in the order `curricc --help` shows them.
COMMANDS = ("run", "simulate", "check", "fmt", "compile", "train", "evaluate", "report", "verify", "bench")


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with a one-line message instead of its usage dump on stderr."""

    def error(self, message: str):  # noqa: D401 - argparse's name
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n(try '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="curricc",
        description="Check, compile, train and evaluate machine-teaching curricula (.curric files).",
    )
    parser.add_argument("--version", action="version", version=f"curricc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"curricdsl.commands.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    try:
        return int(args.run(args) or 0)
    except CurricError as err:
        print(f"curricc {args.command}: error: {err.message}", file=sys.stderr)
        if err.hint:
            print(f"  hint: {err.hint}", file=sys.stderr)
        return err.exit_code
    except KeyboardInterrupt:
        print(f"curricc {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as err:  # a bug of ours: one line, and the traceback only on request
        if os.environ.get("CURRICC_DEBUG"):
            raise
        print(
            f"curricc {args.command}: internal error: {type(err).__name__}: {err} "
            "(set CURRICC_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    sys.exit(main())
