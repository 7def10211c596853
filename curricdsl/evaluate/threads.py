"""How many numba threads a worker process uses: the cores split between the evaluation's workers."""

from __future__ import annotations

import os


def cores() -> int:
    return max(1, os.cpu_count() or 1)


def set_numba_threads(threads: int) -> None:
    """Run in each worker process before its first job (a process pool's or a Dask worker's initializer)."""
    import numba

    numba.set_num_threads(threads)


def start_worker(threads: int) -> None:
    """A local pool's initializer: the worker's numba threads, and its Ctrl-C noted (curricdsl.interrupts), so
    that an interrupt that numba turns into another error is not recorded as the run's failure."""
    from curricdsl.interrupts import note_interrupts

    set_numba_threads(threads)
    note_interrupts()
