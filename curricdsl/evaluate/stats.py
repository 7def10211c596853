"""The statistics of the results table: the Wilson interval of a success rate, and Fisher's exact test of two."""

from __future__ import annotations

import math
from fractions import Fraction


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95% by default); (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # the interval always holds p; rounding can put an end a hair inside it (10 of 10: 0.9999999999999999)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def fisher_exact(a: int, n: int, b: int, m: int) -> float:
    """Two-sided p-value of Fisher's exact test: `a` successes of `n` against `b` of `m`.

    Given the margins, the first group's successes are hypergeometric; the p-value sums the probabilities of
    every table no more probable than the one observed. The weights are exact integers (binomial coefficients),
    so "no more probable" needs no floating-point tolerance."""
    if not (0 <= a <= n and 0 <= b <= m):
        raise ValueError(f"successes must lie within their trials: {a} of {n}, {b} of {m}")
    total, k = n + m, a + b
    weight = lambda x: math.comb(k, x) * math.comb(total - k, n - x)  # noqa: E731
    observed = weight(a)
    tail = sum(w for w in map(weight, range(max(0, k - m), min(k, n) + 1)) if w <= observed)
    return float(Fraction(tail, math.comb(total, n)))
