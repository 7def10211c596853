"""Atomic file writes: a reader never sees half a file, and an interrupted write leaves the old one intact.

What is not a regular file is written in place, never replaced: `-o /dev/null` or `-o /dev/stdout` (a device, a
pipe, a FIFO) must stay what it is. A symlink to a file stays a symlink: the file it points to is replaced.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path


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
    if _special(path):
        with open(path, mode, **encoding) as f:
            f.write(data)
        return
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:  # name the file the user asked for, not the temporary one
        raise OSError(exc.errno, exc.strerror, str(path)) from None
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
