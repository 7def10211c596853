"""Running the jobs of an evaluation on a Dask distributed cluster: a scheduler given by address (machines that
share the evaluation directory), or a local cluster of worker processes.

A job reads and writes only its own run store and is never redone once finished, so a worker that dies, or an
interrupted evaluation, loses at most the generations since its last checkpoint: run the command again.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from pathlib import Path

from curricdsl.errors import UsageError
from curricdsl.evaluate.runs import run_job
from curricdsl.evaluate.threads import set_numba_threads


def _absolute(job):
    """Workers on other machines have other working directories: paths go as absolute paths."""
    return replace(job, curriculum=str(Path(job.curriculum).resolve()), out=str(Path(job.out).resolve()),
                   reuse=tuple(str(Path(d).resolve()) for d in job.reuse))


def check_address(scheduler: str) -> None:
    """Refuse a scheduler address Dask cannot parse, before any work: Client() found it only after the plan was
    made, as an internal error (`missing port number in address 'host'`, `unknown address scheme 'http'`)."""
    try:
        from distributed.comm import registry
        from distributed.comm.addressing import parse_address, parse_host_port
    except ImportError:
        return  # _client says that Dask distributed is missing
    hint = "give the address the scheduler prints, e.g. tcp://10.0.0.5:8786"
    try:
        scheme, location = parse_address(scheduler)
        if scheme not in registry.backends:
            raise ValueError(f"unknown scheme {scheme}://; known: {', '.join(sorted(registry.backends))}")
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
    except ValueError as err:
        raise UsageError(f"--scheduler {scheduler}: not a Dask scheduler address ({err})", hint=hint) from None


def _client(workers: int, scheduler: str | None, threads: int):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError("--executor dask needs Dask distributed, which is not installed",
                         hint="pip install 'curricdsl[dask]'") from None
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as err:
            raise UsageError(f"cannot reach the Dask scheduler at {scheduler} ({err})",
                             hint="start one with `dask scheduler`, and workers with `dask worker ADDRESS`") from None
    # one job per worker process at a time, numba's threads splitting this machine's cores between them
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    client = Client(cluster)
    client.run(set_numba_threads, threads)
    return client, cluster


def run_dask(jobs, workers: int, scheduler: str | None, threads: int, tick, log, order=None) -> dict[int, dict]:
    """Outcomes by job index; `tick(outcome, log)` after each job finishes, in the order they finish. `order`:
    the job indices from the first to start to the last (a higher Dask priority for the earlier)."""
    from distributed import as_completed

    client, cluster = _client(workers, scheduler, threads)
    futures = []
    try:
        # pure=False: a job's result depends on files, not only on its arguments, so never share a cached one
        rank = {k: r for r, k in enumerate(order if order is not None else range(len(jobs)))}
        futures = [client.submit(run_job, _absolute(job), pure=False, key=f"curricc-{k}-{job.name}",
                                 priority=len(jobs) - rank[k]) for k, job in enumerate(jobs)]
        index = {f.key: k for k, f in enumerate(futures)}
        outcomes = {}
        for future in as_completed(futures):
            outcomes[index[future.key]] = future.result()
            tick(outcomes[index[future.key]], log)
        return outcomes
    except BaseException:  # a Ctrl-C, or a job's full disk (runs.run_job): the others' writes would fail too
        client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
