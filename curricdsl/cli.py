"""The `curricc` command: dispatches to one module per subcommand under curricdsl.commands."""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import re
import sys

from curricdsl import __version__
from curricdsl.errors import EXIT_INTERRUPTED, EXIT_USAGE, CurricError

# Each name is a module curricdsl.commands.<name> with `add_parser(subparsers)` setting `run(args) -> int` on its
# parser, and (to keep start-up fast) a one-line `HELP`. Listed in the order `curricc --help` shows them.
COMMANDS = ("run", "simulate", "check", "fmt", "compile", "train", "evaluate", "report", "verify", "bench", "lsp")

# what running a command again after a full disk keeps (the hint of its error)
_AGAIN = {"train": "add --resume to go on from the last checkpoint",
          "evaluate": "finished runs are kept", "run": "finished runs are kept"}

# the commands that compile kernels (with numba), whose caches must be writable
_KERNELS = ("run", "simulate", "train", "evaluate", "report", "verify", "bench")

EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for a program stopped by a closed pipe
_INVALID_CHOICE = re.compile(r"invalid choice: '(?P<value>[^']*)' \(choose from (?P<choices>.*)\)")


class _Parser(argparse.ArgumentParser):
    """argparse that exits 2 with a one-line message (and a did-you-mean) instead of its usage dump on stderr.

    Every parser of curricc takes only its own words: argparse hands a word a subcommand does not know up to
    the top parser, which reports it as `curricc`'s and cannot tell which flag was meant; here the parser that
    met the word refuses it. A flag may still be shortened to an unambiguous prefix (allow_abbrev, argparse's
    default: `--gen` for `--generations`, documented in docs/cli.md)."""

    def parse_known_args(self, args=None, namespace=None):
        self._words = list(sys.argv[1:] if args is None else args)  # for the hint of a file named -x
        parsed, extras = super().parse_known_args(args, namespace)
        if extras:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return parsed, extras

    def error(self, message: str):  # noqa: D401 - argparse's name
        hint = self._dashed_file() or self._suggestion(message)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n{hint}(try '{self.prog} --help')\n")

    def _dashed_file(self) -> str:
        """The hint for a file whose name starts with `-` (argparse takes it for a flag): how to name it."""
        words = getattr(self, "_words", [])
        for word in words[:words.index("--")] if "--" in words else words:
            if word.startswith("-") and word != "-" and word not in self._option_string_actions and \
                    os.path.exists(word):
                return f"  hint: {word} is taken for a flag; to name the file, write ./{word} (or put -- before it)\n"
        return ""

    def _suggestion(self, message: str) -> str:
        """The did-you-mean of a misspelt choice (a subcommand's NAME too) or of an unknown flag: the closest
        choice or flag, else the commands the flag belongs to."""
        choice = _INVALID_CHOICE.search(message)
        if choice:
            close = _closest(choice["value"], [c.strip().strip("'\"") for c in choice["choices"].split(",")], 0.6)
            return f"  hint: did you mean '{close}'?\n" if close else ""
        flags = [w.split("=", 1)[0] for w in message.removeprefix(_UNRECOGNIZED).split() if w.startswith("-")]
        if not message.startswith(_UNRECOGNIZED) or not flags:
            return ""
        close = _closest(flags[0], [s for s in self._option_string_actions if s != "-h"], 0.75)
        if close:
            return f"  hint: did you mean '{close}'?\n"
        others = [prog for prog in _commands_with(flags[0]) if prog != self.prog]
        return f"  hint: {flags[0]} is a flag of {' and '.join(f'`{p}`' for p in others)}\n" if others else ""


_UNRECOGNIZED = "unrecognized arguments: "


def _closest(word: str, words: list[str], cutoff: float) -> str | None:
    """The word of `words` closest to `word`, if it is close enough to be a slip: the same but for case, else
    by difflib without the dashes: every flag has them, and with them `--preset` scores 0.75 against
    `--resume`."""
    same_case = {w.lower(): w for w in words}
    if word.lower() in same_case:  # -O for -o, --Out for --out
        return same_case[word.lower()]
    bare = {w.lstrip("-"): w for w in words}
    close = difflib.get_close_matches(word.lstrip("-"), list(bare), n=1, cutoff=cutoff)
    return bare[close[0]] if close else None


def _commands_with(flag: str) -> list[str]:
    """The commands that take `flag` (an error's hint). Not bench's benchmarks: their flags are the benchmarks'
    own, and reading them imports numba, seconds spent on a typo."""
    sub = argparse.ArgumentParser(prog="curricc").add_subparsers()
    for name in COMMANDS:
        if name != "bench":
            importlib.import_module(f"curricdsl.commands.{name}").add_parser(sub)
    return [f"curricc {name}" for name, parser in sub.choices.items() if flag in parser._option_string_actions]


def command_word(argv: list[str]) -> str | None:
    """The subcommand named in argv: its first word that is not a flag (nor the value of a misplaced --colour)."""
    for k, word in enumerate(argv):
        if not word.startswith("-") and (k == 0 or argv[k - 1] not in ("--colour", "--color")):
            return word
    return None


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of `curricc`; only `command`'s subparser is built whole, the others carry their help line."""
    parser = _Parser(
        prog="curricc",
        description="Check, compile, train and evaluate machine-teaching curricula (.curric files).",
    )
    parser.add_argument("-V", "--version", action="version", version=f"curricc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        module = importlib.import_module(f"curricdsl.commands.{name}")
        if name == command or getattr(module, "HELP", None) is None:
            module.add_parser(sub)
        else:  # listed in --help without importing what the command needs to run
            sub.add_parser(name, help=module.HELP)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; its exit status. As the process's own entry point (no argv), a Ctrl-C that lands once
    the command has finished, while Python shuts down, is ignored: the work is done and written, and the
    status says so (Python would otherwise die of the SIGINT, with no message)."""
    status = _command(sys.argv[1:] if argv is None else list(argv))
    if argv is None:
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return status


def _command(argv: list[str]) -> int:
    word = command_word(argv)
    problem = _misplaced(argv, word)
    if problem:
        sys.stderr.write(problem)
        return EXIT_USAGE
    parser = build_parser(word)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    from curricdsl.commands.options import colour_for_libraries

    try:
        _writable_caches(args)
        with colour_for_libraries(args):
            status = int(args.run(args) or 0)
        if not sys.stdout.closed:  # (the language server closes it on exit)
            sys.stdout.flush()  # a closed pipe shows here, inside the handler, rather than at exit
        return status
    except BrokenPipeError:
        return _quiet_after_broken_pipe()
    except CurricError as err:
        _say_error(args.command, err)
        return err.exit_code
    except KeyboardInterrupt:
        _say(f"curricc {args.command}: interrupted")
        return EXIT_INTERRUPTED
    except OSError as err:  # a path the command could not use: the user's to fix, not a bug of ours
        from curricdsl.commands.paths import os_error

        _say_error(args.command, os_error(err, _AGAIN.get(args.command)))
        return EXIT_USAGE
    except Exception as err:  # a bug of ours: one line, and the traceback only on request
        if os.environ.get("CURRICC_DEBUG"):
            raise
        _say(f"curricc {args.command}: internal error: {type(err).__name__}: {err} "
             "(set CURRICC_DEBUG=1 for the traceback)")
        return 1


def _writable_caches(args) -> None:
    """Before a command that compiles kernels: a build directory that can be written for its curriculum, and a
    note when curricdsl had to choose one, or numba's cache, itself (curricdsl.caches)."""
    if args.command not in _KERNELS:
        return
    from pathlib import Path

    from curricdsl import caches

    where = getattr(args, "dir", None)  # report's and verify's curriculum is the evaluation's copy
    source = Path(getattr(args, "file", None) or (Path(where) / "curriculum.curric" if where else ""))
    if source.name and source.is_file():
        caches.use_writable_build_directory(source)
    for note in caches.notes():
        _say(f"curricc {args.command}: note: {note}")


def _misplaced(argv: list[str], word: str | None) -> str | None:
    """The message for an unknown command word, or for a shared flag written before the command."""
    if word is not None and word not in COMMANDS:
        later = next((k for k, w in enumerate(argv) if w in COMMANDS), None)
        if later is not None and argv[0].startswith("-"):  # `curricc --preset smoke evaluate ...`: the value of a
            flags = argv[:later]                             # command's flag, written before the command
            return (f"curricc: error: {flags[0].split('=')[0]} goes after the command\n"
                    f"  hint: curricc {argv[later]} {' '.join(flags)} ...\n")
        close = difflib.get_close_matches(word, COMMANDS, n=1, cutoff=0.5)
        hint = f"  hint: did you mean '{close[0]}'?\n" if close else ""
        return f"curricc: error: unknown command '{word}'\n{hint}(try 'curricc --help')\n"
    early = argv[:argv.index(word)] if word is not None else argv
    shared = [w for k, w in enumerate(early) if w.split("=")[0] in ("-q", "--quiet", "--colour", "--color")
              or (k > 0 and early[k - 1] in ("--colour", "--color"))]
    if shared:
        return (f"curricc: error: {shared[0].split('=')[0]} goes after the command\n"
                f"  hint: curricc {word or 'COMMAND'} {' '.join(shared)} ...\n")
    return None


def _say_error(command: str, err: CurricError) -> None:
    _say(f"curricc {command}: error: {err.message}" + (f"\n  hint: {err.hint}" if err.hint else ""))


def _say(message: str) -> None:
    try:
        print(message, file=sys.stderr)
    except BrokenPipeError:  # stderr closed too: nothing left to tell
        pass


def _quiet_after_broken_pipe() -> int:
    """The reader went away (`curricc check x | head -1`): stop without a word, and keep Python's exit-time
    flush of stdout from failing again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
