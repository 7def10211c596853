"""A Ctrl-C noted as it lands, so that it ends the work as an interrupt even when it surfaces as another error.

numba's dispatch of the rollout's first-class function kernels can turn a KeyboardInterrupt raised inside it
into another exception (a TypeError from _get_wrapper_address, seen once in CI). The handler installed here
notes each SIGINT before it raises KeyboardInterrupt as Python's own handler does, so that the code that
catches a run's errors can tell the interrupt from a failure of the run, and keep the checkpoint and the
resume instead of recording the run as failed.

A command notes them for as long as it runs (noting_interrupts, which puts the handler before it back); a pool
worker for as long as it runs a job (noting_interrupts around the job), and ignores them in between: the
command that started it stops the pool, and a KeyboardInterrupt raised in an idle worker (or in one still
starting, hence spawned_ignoring_interrupts) would only print a traceback. A note counts only while the
handler is installed, so that one left by an earlier piece of work in the same process (a test, a notebook)
cannot turn a later run's real error into an interrupt.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator

_noted = False


def note_interrupts() -> None:
    """From now on note every SIGINT of this process (the handler is installed on the main thread only, where
    Python delivers signals); the note starts cleared."""
    global _noted
    _noted = False
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _note)


@contextmanager
def noting_interrupts() -> Iterator[None]:
    """Note every SIGINT inside the block; then the SIGINT handler before it is back and the note cleared."""
    global _noted
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    note_interrupts()
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        _noted = False


@contextmanager
def spawned_ignoring_interrupts() -> Iterator[None]:
    """Processes started inside the block begin with SIGINT ignored (an ignored signal stays ignored across
    exec, and Python then leaves it so), until their own code installs a handler; this process ignores a
    Ctrl-C for as long as the block lasts, the few milliseconds of a spawn."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def ignore_interrupts() -> None:
    """From now on ignore SIGINT in this process (an idle pool worker: its parent stops it)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def interrupted() -> bool:
    """Whether a SIGINT has landed since note_interrupts, with the handler still installed."""
    return _noted and signal.getsignal(signal.SIGINT) is _note


def _note(signum, frame):
    global _noted
    _noted = True
    raise KeyboardInterrupt
