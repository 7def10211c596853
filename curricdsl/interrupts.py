"""A Ctrl-C noted as it lands, so that it ends the work as an interrupt even when it surfaces as another error.

numba's dispatch of the rollout's first-class function kernels can turn a KeyboardInterrupt raised inside it
into another exception (a TypeError from _get_wrapper_address, seen once in CI). The handler installed here
notes each SIGINT before it raises KeyboardInterrupt as Python's own handler does, so that the code that
catches a run's errors can tell the interrupt from a failure of the run, and keep the checkpoint and the
resume instead of recording the run as failed.
"""

from __future__ import annotations

import signal
import threading

_noted = False


def note_interrupts() -> None:
    """From now on note every SIGINT of this process (the handler is installed on the main thread only, where
    Python delivers signals); the note starts cleared."""
    global _noted
    _noted = False
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _note)


def interrupted() -> bool:
    """Whether a SIGINT has landed since note_interrupts."""
    return _noted


def _note(signum, frame):
    global _noted
    _noted = True
    raise KeyboardInterrupt
