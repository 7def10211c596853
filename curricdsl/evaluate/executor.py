"""Running the jobs of an evaluation: a local process pool over the cores, progress on the terminal."""

from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

from curricdsl import locks
from curricdsl.evaluate.runs import run_job
from curricdsl.evaluate.threads import cores, start_worker, worker_job
from curricdsl.interrupts import spawned_ignoring_interrupts


def default_workers() -> int:
    return cores()


# A run's work (eta.job_units: generations x population x episodes x steps) from which one process per core
# beats one process with numba's threads over the cores. Measured on 2 cores, alternately: the quick preset
# (a median run of 1.6e7, four waves, each starting a pool whose processes load the kernels) took 148-152 s on
# one process and 149-157 s on two; two paper-strategy driving runs of 120 generations (2.4e7 each) took 44.2 s
# on one process's two threads and 39.5 s on two processes (threads wait for each other at every generation).
LONG_RUN = 2e7


def workers_for(units: list[float]) -> int:
    """The local pool's default size for runs of this work: one process per core when the median run is long,
    else one (whose numba threads take the cores)."""
    if not units:
        return 1
    return default_workers() if sorted(units)[len(units) // 2] >= LONG_RUN else 1


def run_all(jobs, workers: int, label: str, log=print, executor: str = "local",
            scheduler: str | None = None, remaining=None, counted: tuple[int, int] | None = None) -> list[dict]:
    """Run `jobs` (independent of each other) on `workers` processes; returns their outcomes in job order.
    `remaining` (eta.Remaining, of the whole evaluation) adds the training time left to the progress lines, and
    its work per job orders the pool's queue: the longest runs first, so that no long one starts last and
    keeps one process busy while the others wait. `counted` = (jobs before these, jobs in all) numbers the
    progress lines across the waves of an evaluation ([7/7] for the last of seven runs, not [1/1] of its wave).

    Local: one worker runs them in this process with numba's threads over the cores; several workers split
    the cores between them (numba threads per worker = cores // workers). Dask: on the cluster at `scheduler`,
    or on a local cluster of `workers` processes (evaluate/dask_executor.py).
    """
    if not jobs:
        return []
    outcomes: dict[int, dict] = {}
    with _progress(label, len(jobs), remaining, counted) as tick:
        if executor == "dask":
            from curricdsl.evaluate.dask_executor import run_dask

            outcomes = run_dask(jobs, workers, scheduler, max(1, default_workers() // workers), tick, log,
                                _longest_first(jobs, remaining))
        elif workers <= 1:
            for k, job in enumerate(jobs):
                outcomes[k] = run_job(job)
                tick(outcomes[k], log)
        else:
            threads = max(1, default_workers() // workers)
            # spawn: a forked numba thread pool is not safe to reuse. The workers share the evaluation's lock and
            # end once it is gone (evaluate/threads.py): after a kill -9, none writes beside the next evaluation
            pool = ProcessPoolExecutor(workers, mp_context=get_context("spawn"), initializer=start_worker,
                                       initargs=(threads, os.getpid(), locks.inherited()))
            try:
                with spawned_ignoring_interrupts():  # the workers start with submit: no traceback if they are hit
                    futures = {pool.submit(worker_job, jobs[k]): k for k in _longest_first(jobs, remaining)}
                for future in as_completed(futures):
                    outcomes[futures[future]] = future.result()
                    tick(outcomes[futures[future]], log)
            except BaseException:  # a Ctrl-C, or a job's full disk (runs.run_job)
                # the runs keep checkpoints (curricdsl.learn.loop): drop the queue, stop the workers, resume later
                processes = list((getattr(pool, "_processes", None) or {}).values())  # shutdown forgets them
                pool.shutdown(wait=False, cancel_futures=True)
                for process in processes:
                    process.terminate()
                raise
            pool.shutdown(wait=True)
    return [outcomes[k] for k in range(len(jobs))]


def _longest_first(jobs, remaining) -> list[int]:
    """Job indices by their work, longest first (ties and unknown work in job order)."""
    work = remaining.left if remaining is not None else {}
    return sorted(range(len(jobs)), key=lambda k: -work.get(jobs[k].name, 0.0))


class _progress:
    """A rich progress bar on a terminal; one line per finished job otherwise."""

    def __init__(self, label: str, total: int, remaining=None, counted: tuple[int, int] | None = None):
        self.label, self.total, self.done, self.bar = label, total, 0, None
        self.remaining = remaining
        self.before, self.of = counted if counted is not None else (0, total)

    def __enter__(self):
        if sys.stderr.isatty():
            from rich.progress import Progress

            self.bar = Progress(transient=False)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=self.total)
        return self.tick

    def tick(self, outcome: dict, log) -> None:
        self.done += 1
        status = {"skipped": "already done, kept", "reused": f"reused {outcome.get('from')} (same fingerprint)"
                  }.get(outcome["status"], outcome["status"])
        text = f"[{self.before + self.done}/{self.of}] {outcome['job']}: {status}"
        if "pass_rate" in outcome:
            text += f", held-out pass rate {outcome['pass_rate']:.2f}"
        if outcome["status"] == "failed":
            text += f" ({outcome['error']})"
        if self.remaining is not None:
            self.remaining.finished(outcome)
            left = self.remaining.text()
            text += f"; {left}" if left else ""
        if self.bar is not None:
            self.bar.update(self.task, advance=1)
            self.bar.console.print(text)
        else:
            log(text, flush=True)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False
