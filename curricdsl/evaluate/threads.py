"""How many numba threads a worker process uses: the cores split between the evaluation's workers."""

from __future__ import annotations

import os


def cores() -> int:
    return max(1, os.cpu_count() or 1)


def set_numba_threads(threads: int) -> None:
    """Run in each worker process before its first job (a process pool's or a Dask worker's initializer)."""
    import numba

    numba.set_num_threads(threads)


_LOCKS: list[int] = []  # never closed: the lock goes with the process


def start_worker(threads: int, parent: int | None = None, locks=()) -> None:
    """A local pool's initializer: the worker's numba threads, and a Ctrl-C ignored while it waits for a job
    (curricdsl.interrupts; worker_job notes them during one). parent: the evaluation's pid, the worker ends
    once it is gone; locks: the descriptors of the evaluation's lock (curricdsl.locks.inherited), left open
    here so that the lock is held while the worker lives."""
    from curricdsl.interrupts import ignore_interrupts

    set_numba_threads(threads)
    ignore_interrupts()
    _LOCKS.extend(locks)
    if parent is not None:
        _exit_with_parent(parent)


def _exit_with_parent(parent: int, every: float = 0.2) -> None:
    """End this worker once the evaluation that started it is gone. Killed with kill -9, the evaluation
    left its workers training on: they wrote into the run stores beside the evaluation started again (whose
    lock the dead one no longer held, curricdsl/locks.py), then idled for good. Ended here, mid-run, a worker
    loses only the generations since the run's last checkpoint, as the killed evaluation did. `parent` is
    given, not read here: a worker still starting when the evaluation died has another parent already."""
    import threading
    import time

    def watch() -> None:
        while os.getppid() == parent:  # an orphan is given another parent (init, or a subreaper)
            time.sleep(every)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def worker_job(job):
    """run_job in a local pool's worker, its Ctrl-C noted (curricdsl.interrupts) for as long as the job runs: the
    run checkpoints and the interrupt reaches the pool, and an interrupt that numba turns into another error is
    not recorded as the run's failure."""
    from curricdsl.evaluate.runs import run_job
    from curricdsl.interrupts import noting_interrupts

    with noting_interrupts():
        return run_job(job)
