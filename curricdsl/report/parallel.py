"""The rows' sections of a report, built side by side in forked processes.

Drawing figures (PNGs and the generations' GIFs) is most of a report's time, and each row's figures are its own:
a row's section is a function of the evaluation alone. So the rows are spread over processes forked from this
one, which inherit the loaded evaluation instead of receiving it; each sends back its section's blocks (text,
tables, PNG and GIF bytes), which are added in row order: the same document, byte for byte, as one process
builds. Without fork (Windows), or with one worker, the rows are built here; so are the rows left when a
worker dies or no process can be forked.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

# What a forked worker reads: set before the pool starts, inherited by the fork, never pickled.
_INHERITED: tuple | None = None


def default_workers() -> int:
    """One per core, at most four (a report has a few tens of figures)."""
    from curricdsl.evaluate.threads import cores

    return min(4, cores())


def row_blocks(build_row, rows: list, workers: int | None = None, log=lambda message: None):
    """Yield, for each row in order, the blocks `build_row(row)` adds to a document."""
    global _INHERITED
    workers = default_workers() if workers is None else workers
    if workers <= 1 or len(rows) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        for row in rows:
            log(f"row {row.key}")
            yield build_row(row)
        return
    _INHERITED = (build_row, rows)
    done = 0
    try:
        with ProcessPoolExecutor(min(workers, len(rows)), mp_context=multiprocessing.get_context("fork")) as pool:
            for blocks in pool.map(_forked, range(len(rows))):
                log(f"row {rows[done].key}")
                done += 1
                yield blocks
    except (BrokenProcessPool, OSError) as exc:  # no fork here, or a worker died: the rest in this process
        log(f"the report's workers stopped ({type(exc).__name__}: {exc}); building the other rows here")
    finally:
        _INHERITED = None
    for row in rows[done:]:
        log(f"row {row.key}")
        yield build_row(row)


def _forked(index: int) -> list:
    build_row, rows = _INHERITED
    return build_row(rows[index])
