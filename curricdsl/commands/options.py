"""What every subcommand shares: how its parser is made, the flags `--colour` and `-q`, and the metavariables."""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager

# One spelling per kind of value, in every subcommand's usage line.
FILE, DIR = "FILE", "DIR"
COLOURS = ("auto", "always", "never")


def add_command(sub, name: str, help: str, description: str, shared: bool = True):
    """The subparser of one command, with the shared flags on it (`shared=False` for a command whose
    subcommands take them instead: flags go after the last word of the command)."""
    parser = sub.add_parser(name, help=help, description=description)
    if shared:
        add_shared_flags(parser)
    return parser


def add_shared_flags(parser) -> None:
    shared = parser.add_argument_group("shared by every command")
    shared.add_argument("--colour", "--color", choices=COLOURS, default="auto",
                        help="colour the output: auto (default) only on a terminal, always, or never")
    shared.add_argument("-q", "--quiet", action="store_true",
                        help="print no progress or status lines, only results and errors")


def use_colour(args, stream=None) -> bool:
    """Whether to colour what goes to `stream` (stdout by default) under the command's --colour."""
    choice = getattr(args, "colour", "auto")
    if choice != "auto":
        return choice == "always"
    stream = stream if stream is not None else sys.stdout
    return bool(getattr(stream, "isatty", lambda: False)()) and "NO_COLOR" not in os.environ


@contextmanager
def colour_for_libraries(args):
    """While the command runs, pass --colour on to rich (tables, progress bars) through the NO_COLOR and
    FORCE_COLOR conventions it reads; the environment is put back after (main may run in-process)."""
    choice = getattr(args, "colour", "auto")
    saved = {key: os.environ.get(key) for key in ("NO_COLOR", "FORCE_COLOR")}
    if choice == "never":
        os.environ["NO_COLOR"] = "1"
        os.environ.pop("FORCE_COLOR", None)
    elif choice == "always":
        os.environ["FORCE_COLOR"] = "1"
        os.environ.pop("NO_COLOR", None)
    try:
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def status(args, message: str, stream=None) -> None:
    """A progress or status line (on stderr unless `stream` says otherwise), unless -q."""
    if not getattr(args, "quiet", False):
        print(message, file=stream if stream is not None else sys.stderr, flush=True)


def check_runs(runs: int) -> int:
    """A --runs flag within what a strategy may ask for (curricdsl.schema.MAX_RUNS); its last seed is checked
    once the seed is known (curricdsl.schema.last_seed_beyond)."""
    from curricdsl.errors import UsageError
    from curricdsl.schema import MAX_RUNS

    if runs < 1 or runs > MAX_RUNS:
        raise UsageError(f"--runs must be from 1 to {MAX_RUNS}, got {runs}",
                         hint="runs are independent repetitions; 10 is the paper's")
    return runs


def must_be(error: dict) -> str:
    """What a value refused by pydantic must be, from one of its errors, in the project's words: "must be at least
    4", "must be at most 1000", else pydantic's own message without its "Value error, "."""
    bounds = error.get("ctx") or {}
    if error["type"] == "greater_than_equal":
        return f"must be at least {bounds['ge']}"
    if error["type"] == "less_than_equal":
        return f"must be at most {bounds['le']}"
    return error["msg"].removeprefix("Value error, ")
