"""The expert over a grid of (N, n): the simulator's check against Strömbom 2014's published success region.

Strömbom et al. 2014 report that their shepherd always succeeds for n from N-1 down to about 0.53 N and,
for N > 30, that success falls from certain to rare as n goes from 0.53 N down to about 3 log N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.episodes import run_controller
from sim.settings import WorldSettings


@dataclass(frozen=True)
class Cell:
    """The expert's record at one (N, n)."""

    N: int
    n: int
    episodes: int
    success_rate: float
    mean_steps: float | None

    @property
    def region(self) -> str:
        """Which part of Strömbom's published picture this (N, n) falls in."""
        if self.n >= 0.53 * self.N:
            return "always succeeds"
        if self.N <= 30:
            return "not stated (N <= 30)"
        if self.n >= 3 * math.log(self.N):
            return "falls from certain to rare"
        return "very rare"


def neighbour_grid(N: int, fractions) -> list[int]:
    """Distinct neighbour counts n = round(f (N-1)), at least 1, for the given fractions of N-1."""
    return sorted({max(1, min(N - 1, round(f * (N - 1)))) for f in fractions})


def sweep(sizes, fractions, episodes: int, seed: int, steps: int, progress=None) -> list[Cell]:
    """Run the expert over every (N, n) of the grid; `progress(done, total)` is called after each cell."""
    grid = [(N, n) for N in sizes for n in neighbour_grid(N, fractions)]
    cells = []
    for k, (N, n) in enumerate(grid):
        summary, _ = run_controller("strombom", WorldSettings(N=N, n=n), episodes, seed, steps)
        cells.append(Cell(N, n, episodes, summary.success_rate, summary.mean_steps))
        if progress:
            progress(k + 1, len(grid))
    return cells
