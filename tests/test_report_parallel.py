"""The report's rows built in forked workers: in row order, by other processes, and the rows of a worker that
died built here instead of lost."""

from __future__ import annotations

import os
from dataclasses import dataclass

from curricdsl.report.parallel import row_blocks

PARENT = os.getpid()


@dataclass(frozen=True)
class Row:
    key: str


ROWS = [Row(k) for k in ("formative/a", "formative/b", "summative/c", "summative/d", "summative/e")]


def _blocks(row: Row) -> list:
    return [row.key.upper(), os.getpid()]


def test_the_rows_come_back_in_order_built_by_other_processes():
    logged = []
    got = list(row_blocks(_blocks, ROWS, workers=2, log=logged.append))
    assert [b[0] for b in got] == [r.key.upper() for r in ROWS]
    assert any(b[1] != PARENT for b in got)
    assert logged == [f"row {r.key}" for r in ROWS]


def test_one_worker_builds_here():
    assert [b[1] for b in row_blocks(_blocks, ROWS, workers=1)] == [PARENT] * len(ROWS)


def _dies_on_c(row: Row) -> list:
    if row.key == "summative/c" and os.getpid() != PARENT:
        os._exit(3)  # a worker killed mid-report
    return _blocks(row)


def test_the_rows_of_a_dead_worker_are_built_here():
    logged = []
    got = list(row_blocks(_dies_on_c, ROWS, workers=2, log=logged.append))
    assert [b[0] for b in got] == [r.key.upper() for r in ROWS]
    assert got[2][1] == PARENT  # row c, whose worker died, was built in this process
    assert any("workers stopped" in line for line in logged)
