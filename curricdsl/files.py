"""Atomic file writes: a reader never sees half a file, and an interrupted write leaves the old one intact.

What is not a regular file is written in place, never replaced: `-o /dev/null` or `-o /dev/stdout` (a device, a
pipe, a FIFO) must stay what it is. A symlink to a file stays a symlink: the file it points to is replaced.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

_NAME_MAX = 255  # bytes in one file name on Linux's file systems (and macOS's)


def out_of_room(exc: BaseException) -> bool:
    """Whether a write failed for want of room or of a writable disk: the next writes there fail too, so the
    work stops rather than going on to fail the same way (an evaluation's runs)."""
    return isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


def with_file(exc: BaseException, where: Path) -> BaseException:
    """`exc`, an OSError that names no file (the write of a full disk's append, in curricdsl.learn) given
    `where` (the run directory it was writing in) as its file; any other exception as it is."""
    if not isinstance(exc, OSError) or exc.filename is not None:
        return exc
    return OSError(exc.errno, exc.strerror, str(where))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _special(path: Path) -> bool:
    """Whether `path` (its symlinks followed) is there and is not a regular file: a device, a pipe, a FIFO."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def write_atomic(path: Path, data: str | bytes) -> None:
    """Write `data` to a temporary file beside `path`, fsync it, then rename it over `path`.

    The file gets the permissions a plain open() would give (mkstemp's own are owner-only). A path that is not a
    regular file (a device, a FIFO) is written in place; a symlink's target is replaced, the link kept.
    """
    path = Path(path)
    mode = "wb" if isinstance(data, bytes) else "w"
    encoding = {} if mode == "wb" else {"encoding": "utf-8"}
    try:
        _write(path, data, mode, encoding)
    except OSError as exc:  # name the file the user asked for: a full disk's write and fsync name none, and
        if exc.filename is not None and not _temporary(str(exc.filename)):  # mkstemp's is the temporary file
            raise
        raise OSError(exc.errno, exc.strerror, str(path)) from None


def _write(path: Path, data: str | bytes, mode: str, encoding: dict) -> None:
    if _special(path):
        with open(path, mode, **encoding) as f:
            f.write(data)
        return
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_temporary_prefix(path.name), suffix=".tmp")
    os.fchmod(fd, 0o666 & ~_umask())
    try:
        with os.fdopen(fd, mode, **encoding) as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _temporary(name: str) -> bool:
    base = os.path.basename(name)
    return base.startswith(".") and base.endswith(".tmp")


def _temporary_prefix(name: str) -> str:
    """`.NAME.`, NAME cut so that the temporary file's name (with mkstemp's 8 characters and `.tmp`) fits in
    the 255 bytes a file name may have: a long name the file system takes must not fail as "file name too
    long" because of the temporary file beside it."""
    room = _NAME_MAX - len(".") - len(".") - 8 - len(".tmp")
    return "." + os.fsencode(name)[:room].decode("utf-8", "ignore") + "."  # (a character cut in two is dropped)
