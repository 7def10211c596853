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
    """A local pool's initializer: the worker's numba threads, and a Ctrl-C ignored while it waits for a job
    (curricdsl.interrupts; worker_job notes them during one)."""
    from curricdsl.interrupts import ignore_interrupts

    set_numba_threads(threads)
    ignore_interrupts()


def worker_job(job):
    """run_job in a local pool's worker, its Ctrl-C noted (curricdsl.interrupts) for as long as the job runs: the
    run checkpoints and the interrupt reaches the pool, and an interrupt that numba turns into another error is
    not recorded as the run's failure."""
    from curricdsl.evaluate.runs import run_job
    from curricdsl.interrupts import noting_interrupts

    with noting_interrupts():
        return run_job(job)
