"""Whole-number flags (the benchmarks', and the bounds `simulate` checks), checked where argparse reads them.

A benchmark's counts (steps, episodes, repeats, seeds...) reach numba kernels, pydantic models and `min()` of the
timings; an out-of-range one used to end there, as an internal error or pydantic's text, or gave figures of
nothing (`--runs 0` projected 0 minutes). `count(low, high)` is an argparse type, so argparse refuses the value
with the flag's name and exit 2 before any work.
"""

from __future__ import annotations

import argparse
from typing import Callable


def count(low: int = 1, high: int | Callable[[], int] | None = None):
    """An argparse type: a whole number from `low` to `high` (no upper bound when None). `high` may be a function,
    called when a value is read, so that a bound kept in a pydantic model is not imported to build the parser."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        top = high() if callable(high) else high
        if value < low or (top is not None and value > top):
            bound = f"from {low} to {top}" if top is not None else f"at least {low}"
            raise argparse.ArgumentTypeError(f"must be {bound}, got {value}")
        return value

    parse.__name__ = "count"
    return parse


def max_sheep() -> int:
    """The largest flock the world takes (WorldSettings.N's bound)."""
    from sim.settings import WorldSettings

    return next(m.le for m in WorldSettings.model_fields["N"].metadata if hasattr(m, "le"))


def max_runs() -> int:
    from curricdsl.schema import MAX_RUNS

    return MAX_RUNS


def max_seed() -> int:
    from curricdsl.schema import MAX_SEED

    return MAX_SEED
