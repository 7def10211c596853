"""The exceptions the command line turns into one-line messages and exit statuses."""

from __future__ import annotations

EXIT_OK = 0
EXIT_FAILURE = 1  # the work itself failed (a check found errors, a run broke)
EXIT_USAGE = 2  # bad flags, unreadable or missing files
EXIT_INTERRUPTED = 130


class CurricError(Exception):
    """An error meant for the user: printed as one line, never as a traceback."""

    exit_code = EXIT_FAILURE

    def __init__(self, message: str, hint: str | None = None):
        super().__init__(message)
        self.message = message
        self.hint = hint


class UsageError(CurricError):
    """The command was called wrongly, or a file it names cannot be read."""

    exit_code = EXIT_USAGE


class WorkError(CurricError):
    """The work ran and failed (errors in a curriculum, a broken run)."""

    exit_code = EXIT_FAILURE


def said(err: BaseException) -> str:
    """An error as a log line or a report says it: a CurricError in its own words, any other (unexpected) with
    its type's name."""
    return err.message if isinstance(err, CurricError) else f"{type(err).__name__}: {err}"
