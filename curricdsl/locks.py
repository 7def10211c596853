"""One writer at a time in a directory of results: an advisory lock (flock) on DIR/.curricc.lock.

Two `curricc evaluate` into one --out, or two `train --resume` of one run, each went on from the checkpoints
the other wrote and appended to the same history.jsonl: the run's history came out with the rows of both,
interleaved. A command that writes into such a directory holds its lock alone for as long as it writes; one
that reads the directory whole (`report`, `verify`) holds it beside other readers, so that it never reads a
directory being rewritten. The lock is taken without waiting: a second command is refused at once, and told
which command holds it (pid, host, since when), as the holder wrote into the lock file.

The kernel releases a flock when its holder exits, however it exits (kill -9 too), so the lock file of a dead
process blocks nothing. The file is left in place: removing it would let one process lock the old file and
another a new one of the same name, both at once.

The processes of an evaluation's pool share its lock (inherited(), passed to them as they are spawned): a
flock is held until every process with the file open has exited, so the workers of an evaluation killed with
kill -9, which go on writing until they notice (evaluate/threads.py), keep the next evaluation out meanwhile.
"""

from __future__ import annotations

import json
import os
import socket
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from curricdsl.errors import UsageError

try:
    import fcntl
except ImportError:  # not POSIX: no locking, as before
    fcntl = None

LOCK = ".curricc.lock"
_HELD: set[int] = set()  # the descriptors of the locks this process holds alone


class Busy(UsageError):
    """A directory another curricc command holds."""


@contextmanager
def writing(directory: Path, command: str, hint: str) -> Iterator[None]:
    """Hold the lock of `directory` alone (making the directory and its lock file if need be) while `command`
    (e.g. "curricc evaluate") writes there; Busy, with `hint`, when another command holds it."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    fd = os.open(directory / LOCK, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        if fcntl is not None:
            _lock(fd, fcntl.LOCK_EX, directory, hint)
            os.ftruncate(fd, 0)
            os.pwrite(fd, (json.dumps(_me(command)) + "\n").encode(), 0)
        _HELD.add(fd)
        yield
    finally:
        _HELD.discard(fd)
        os.close(fd)  # releases the lock, unless a worker spawned meanwhile still has it


@contextmanager
def reading(directory: Path, hint: str) -> Iterator[None]:
    """Hold the lock of `directory` beside other readers; Busy, with `hint`, while a command writes there. A
    directory without a lock file (never written by a command that locks, or not ours) is read without one:
    a reader makes no file in what it reads."""
    try:
        fd = os.open(Path(directory) / LOCK, os.O_RDONLY)
    except OSError:
        yield
        return
    try:
        if fcntl is not None:
            _lock(fd, fcntl.LOCK_SH, directory, hint)
        yield
    finally:
        os.close(fd)


def _lock(fd: int, mode: int, directory, hint: str) -> None:
    """flock(fd, mode) without waiting; Busy, naming the holder, when another process holds it."""
    try:
        fcntl.flock(fd, mode | fcntl.LOCK_NB)
    except BlockingIOError:
        raise Busy(f"{directory}: {_holder(fd)}", hint) from None


class inherited:
    """The locks this process holds, for a process it spawns (as an argument of the process): pickled while
    multiprocessing spawns it, each descriptor is passed on to the child, which then holds the same lock.
    Unpickled there, it is the tuple of the descriptors, to be kept open for as long as the child lives."""

    def __init__(self):
        self.fds = tuple(_HELD)

    def __reduce__(self):
        from multiprocessing.reduction import DupFd

        return _detached, tuple(DupFd(fd) for fd in self.fds)


def _detached(*dups) -> tuple[int, ...]:
    return tuple(dup.detach() for dup in dups)


def _me(command: str) -> dict:
    return {"pid": os.getpid(), "host": socket.gethostname(), "command": command,
            "since": time.strftime("%Y-%m-%d %H:%M:%S", time.localtime())}


def _holder(fd: int) -> str:
    """Who holds the lock on `fd`, in words: the writer that wrote itself into the file, else readers (a
    shared lock can be had beside them), else a command that has not written itself in yet."""
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        pass
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return "in use: another curricc command (`report` or `verify`) is reading it now"
    try:
        who = json.loads(os.pread(fd, 4096, 0).decode("utf-8"))
        return (f"in use: `{who['command']}` (pid {who['pid']} on {who['host']}, since {who['since']}) is "
                "writing into it now")
    except (OSError, ValueError, KeyError, TypeError):
        return "in use: another curricc command is writing into it now"
