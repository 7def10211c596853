"""Files and directories named on the command line: checked before any work, each problem a one-line UsageError."""

from __future__ import annotations

import errno
import os
from pathlib import Path

from curricdsl.errors import UsageError


# what to do about a file that could not be written, by its cause
_HINTS = {
    errno.ENOSPC: "the disk is full: free some space on it, or write elsewhere, and run the command again",
    errno.EDQUOT: "the disk quota is used up: free some space, or write elsewhere, and run the command again",
    errno.EROFS: "the file system is mounted read-only: write elsewhere, or copy the files to a writable "
                 "directory",
    errno.ENAMETOOLONG: "a file name has at most 255 bytes: choose a shorter one",
}


def write_hint(exc: OSError, again: str | None = None) -> str | None:
    """The hint for a write that failed with `exc`; `again` says what running the command again keeps."""
    hint = _HINTS.get(exc.errno)
    if hint and again and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        hint += f" ({again})"
    return hint


def os_error(exc: OSError, again: str | None = None) -> UsageError:
    """An OSError as the usage error it is, one line: `PATH: CAUSE` (exit 2), with a hint for a full disk, a
    read-only one or a name too long."""
    where = exc.filename if exc.filename is not None else "a file"
    cause = exc.strerror or str(exc) or type(exc).__name__
    if exc.filename2 is not None:
        where = f"{where} -> {exc.filename2}"
    return UsageError(f"{where}: {cause[:1].lower() + cause[1:]}", hint=write_hint(exc, again))


def read(path: str) -> bytes:
    """The bytes of a file, or a UsageError saying why it cannot be read."""
    try:
        with open(path, "rb") as handle:
            return handle.read()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"{path}: is a directory, not a .curric file") from None
    except OSError as exc:
        raise UsageError(f"{path}: cannot read it ({exc.strerror or exc})") from None


def curriculum_file(path: str) -> Path:
    """`path` as a readable file (a directory or a missing file is a usage error)."""
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{path}: is a directory, not a .curric file")
    if not p.exists():
        raise UsageError(f"{path}: no such file")
    if not os.access(p, os.R_OK):
        raise UsageError(f"{path}: cannot read it (permission denied)")
    return p


def existing_directory(path: str, what: str = "a directory", flag: str = "", hint: str | None = None) -> Path:
    """`path` as an existing directory (a file or a missing path is a usage error); `what` names it, `flag` is
    the option that gave it."""
    p = Path(path)
    if p.is_dir():
        return p
    where = f"{flag} {path}" if flag else path
    if p.exists():
        raise UsageError(f"{where}: is a file, not {what}", hint=hint)
    raise UsageError(f"{where}: no such directory", hint=hint)


def output_directory(path: str | Path, hint: str = "choose another output directory") -> Path:
    """`path` as a directory that exists or can be made, without making it (a run that stops early leaves none).

    Refused: a path where a file is, one below a file, one under an ancestor that cannot be written, and an
    existing directory that cannot be written (a read-only file system): the command would work and then
    fail at its first file.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f"{path}: is a file, not a directory", hint="choose another output directory")
    ancestor = _existing(p)
    if not ancestor.is_dir():
        raise UsageError(f"{path}: cannot make this directory: {ancestor} is a file")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        where = f"cannot write in this directory: it {_unwritable(p)}" if ancestor == p else \
            f"cannot make this directory: {ancestor} {_unwritable(ancestor)}"
        raise UsageError(f"{path}: {where}", hint=hint)
    return p


def output_file(path: str | Path, inputs=()) -> Path:
    """`path` as a file that can be written, checked before any work: refused are a directory in its place, a
    file among its ancestors, a directory that cannot be written (the file is written beside itself and
    renamed over: even an existing file needs it), one of the command's `inputs`, and a curriculum (nothing a
    command writes is one: `-o` there is a slip that would lose the user's file)."""
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{path}: is a directory, not a file", hint="name a file to write")
    for given in inputs:
        if p.exists() and Path(given).exists() and os.path.samefile(p, given):
            raise UsageError(f"{path}: is the input {given}; writing there would replace it",
                             hint="name another file to write")
    if p.suffix == ".curric" and p.exists():
        raise UsageError(f"{path}: is a curriculum; writing there would replace it", hint="name another file to write")
    target = Path(os.path.realpath(p))  # a symlink's file is the one replaced
    ancestor = _existing(target.parent)
    if not ancestor.is_dir():
        raise UsageError(f"{path}: cannot write it: {ancestor} is a file, not a directory")
    in_place = target.exists() and not target.is_file()  # a device or a FIFO: written, not replaced
    if not in_place and not os.access(ancestor, os.W_OK | os.X_OK):
        raise UsageError(f"{path}: cannot write it: {ancestor} {_unwritable(ancestor)}",
                         hint="name a file in a writable directory")
    return p


def _existing(p: Path) -> Path:
    """`p`, else its nearest ancestor that exists."""
    while not p.exists() and p.parent != p:
        p = p.parent
    return p


def _unwritable(directory: Path) -> str:
    """Why a directory cannot be written, as the end of a sentence about it."""
    try:
        if os.statvfs(directory).f_flag & os.ST_RDONLY:
            return "is on a read-only file system"
    except OSError:
        pass
    return "is not writable"
