"""How many numba threads a worker process uses: the cores split between the evaluation's workers."""

from __future__ import annotations

import os


def cores() -> int:
    return max(1, os.cpu_count() or 1)


def set_numba_threads(threads: int) -> None:
    """Run in each worker process before its first job (a process pool's or a Dask worker's initializer)."""
    import numba

    numba.set_num_threads(threads)
