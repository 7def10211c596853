"""PDE's operators as small pure functions: parent choice, DE crossover, Gaussian mutation, switches, repairs.

After Abbass, Sarker and Newton, "PDE: a Pareto-frontier differential evolution approach for multi-objective
optimization problems" (CEC 2001) and Abbass, "The self-adaptive Pareto differential evolution algorithm"
(CEC 2002, SPDE/SPANN): child_i = a1_i + N(0,1) * (a2_i - a3_i) where U(0,1) < crossover rate or i = z, else
a1_i; then, with probability equal to the mutation rate, add N(0, mutation rate). REFERENCE §2 step 3-4.

Every function takes the numpy Generator first and returns new arrays; none draws from a global state.
Arrays of children are (n, ...) with one row per child.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Gene kinds of a Genome.
FIXED, REAL, SWITCH, CROSSOVER_RATE, MUTATION_RATE = 0, 1, 2, 3, 4


@dataclass(frozen=True, eq=False)
class Genome:
    """Which entries of a flat row PDE changes, and how.

    real: indices of real-valued genes (weights, decision variables), with optional bounds lower/upper
    (same length as real; +-inf for unbounded). switches: indices of 0/1 genes (hidden-unit switches).
    crossover, mutation: indices of the self-adapted rates. Every other entry is fixed (copied from a1).
    gates: for every real gene the row index of the switch that gates it (-1: always expressed); a gated
    gene is not expressed while its switch is off (a switched-off unit's weights), see `expressed`.
    """

    size: int
    real: np.ndarray
    switches: np.ndarray
    crossover: int
    mutation: int
    lower: np.ndarray
    upper: np.ndarray
    gates: np.ndarray

    @staticmethod
    def make(size, real, switches, crossover, mutation, lower=-np.inf, upper=np.inf, gates=None) -> "Genome":
        real = np.asarray(real, dtype=np.int64)
        switches = np.asarray(switches, dtype=np.int64)
        lower = np.broadcast_to(np.asarray(lower, dtype=np.float64), real.shape).copy()
        upper = np.broadcast_to(np.asarray(upper, dtype=np.float64), real.shape).copy()
        gates = np.full(real.shape, -1, dtype=np.int64) if gates is None else np.asarray(gates, dtype=np.int64)
        used = np.concatenate([real, switches, [crossover, mutation]])
        if len(np.unique(used)) != len(used) or used.min() < 0 or used.max() >= size:
            raise ValueError("genome indices must be distinct and inside the row")
        if np.any(lower > upper):
            raise ValueError("genome bounds need lower <= upper")
        if gates.shape != real.shape or not np.all((gates == -1) | np.isin(gates, switches)):
            raise ValueError("every gate must be -1 or the index of a switch, one per real gene")
        return Genome(size, real, switches, int(crossover), int(mutation), lower, upper, gates)

    @staticmethod
    def vector(n: int, lower=0.0, upper=1.0) -> "Genome":
        """n bounded decision variables followed by the crossover and mutation rates (K = n + 2)."""
        return Genome.make(n + 2, np.arange(n), np.arange(0), n, n + 1, lower, upper)

    @property
    def evolved(self) -> np.ndarray:
        """Indices crossed over element-wise: the real genes, then the switches."""
        return np.concatenate([self.real, self.switches])

    @property
    def bounded(self) -> bool:
        return bool(np.isfinite(self.lower).any() or np.isfinite(self.upper).any())

    def random(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n random rows: bounded real genes U(lower, upper), unbounded N(0, 1); switches Bernoulli(1/2);
        rates U(0, 1); fixed entries 0."""
        rows = np.zeros((n, self.size), dtype=np.float64)
        finite = np.isfinite(self.lower) & np.isfinite(self.upper)
        u = rng.random((n, len(self.real)))
        g = rng.standard_normal((n, len(self.real)))
        lo, hi = np.where(finite, self.lower, 0.0), np.where(finite, self.upper, 1.0)
        rows[:, self.real] = np.where(finite, lo + u * (hi - lo), g)
        rows[:, self.switches] = (rng.random((n, len(self.switches))) < 0.5).astype(np.float64)
        rows[:, self.crossover] = rng.random(n)
        rows[:, self.mutation] = rng.random(n)
        return rows


# ---------------------------------------------------------------- repairs: bring x back into [lower, upper]


def repair_clip(rng: np.random.Generator, x, lower, upper):
    """Clip onto the nearest bound (the default: REFERENCE §2 does not know the original's repair)."""
    return np.clip(x, lower, upper)


def repair_reflect(rng: np.random.Generator, x, lower, upper):
    """Reflect off the bounds (repeatedly, so any overshoot lands inside)."""
    width = upper - lower
    with np.errstate(invalid="ignore"):
        y = np.mod(x - lower, 2.0 * width)
        y = np.where(y > width, 2.0 * width - y, y) + lower
    return np.where(np.isfinite(width) & (width > 0), y, np.clip(x, lower, upper))


def repair_redraw(rng: np.random.Generator, x, lower, upper):
    """Replace an out-of-bounds value by a fresh U(lower, upper) draw (inside values are kept)."""
    x = np.asarray(x, dtype=np.float64)
    lo = np.broadcast_to(lower, x.shape)
    hi = np.broadcast_to(upper, x.shape)
    fresh = lo + rng.random(x.shape) * (hi - lo)
    out = (x < lo) | (x > hi)
    return np.where(out & np.isfinite(fresh), fresh, np.clip(x, lo, hi))


REPAIRS = {"clip": repair_clip, "reflect": repair_reflect, "redraw": repair_redraw}


# ---------------------------------------------------------------- reproduction


def pick_parents(rng: np.random.Generator, n_survivors: int, n_children: int) -> np.ndarray:
    """(n_children, 3) int: a main parent a1 and two supporting parents a2, a3, distinct within each row,
    uniformly at random from the survivors (PDE 2001). Needs n_survivors >= 3."""
    if n_survivors < 3:
        raise ValueError(f"DE needs at least 3 distinct parents, got {n_survivors}")
    keys = rng.random((n_children, n_survivors))
    return np.argsort(keys, axis=1, kind="stable")[:, :3]


def de_step(rng: np.random.Generator, n: int, k: int, step: str) -> np.ndarray:
    """The N(0,1) factor of a1 + N(0,1)*(a2 - a3): "per_element" draws (n, k), "per_child" one per child (n, 1)."""
    if step == "per_element":
        return rng.standard_normal((n, k))
    if step == "per_child":
        return rng.standard_normal((n, 1))
    raise ValueError(f"step must be 'per_element' or 'per_child', got {step!r}")


def crossover_mask(rng: np.random.Generator, rate: np.ndarray, k: int) -> np.ndarray:
    """(n, k) bool: element i of child c crosses if U(0,1) < rate[c] or i = z_c, z_c uniform in [0, k)."""
    n = len(rate)
    mask = rng.random((n, k)) < rate[:, None]
    if k:
        z = rng.integers(0, k, size=n)
        mask[np.arange(n), z] = True
    return mask


def de_rates(rng: np.random.Generator, r1, r2, r3, repair, lower=0.0, upper=1.0):
    """A child's self-adapted rate the DE way, r1 + N(0,1)*(r2 - r3), then repaired into [lower, upper]
    (SPDE, Abbass 2002: always applied, no crossover test)."""
    r = r1 + rng.standard_normal(len(r1)) * (r2 - r3)
    return repair(rng, r, lower, upper)


def gaussian_mutation(rng: np.random.Generator, x: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """With probability rate[c] per element add N(0, rate[c]) (rate read as the standard deviation)."""
    hit = rng.random(x.shape) < rate[:, None]
    noise = rng.standard_normal(x.shape) * rate[:, None]
    return np.where(hit, x + noise, x)


def flip_mutation(rng: np.random.Generator, bits: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """With probability rate[c] per switch flip it (0 <-> 1)."""
    hit = rng.random(bits.shape) < rate[:, None]
    return np.where(hit, 1.0 - bits, bits)


def expressed(rows: np.ndarray, genome: Genome) -> np.ndarray:
    """(n, len(evolved)) the evolved genes as they act: a gated real gene reads 0 while its switch is off
    (so two networks that differ only in a switched-off unit's weights are the same network)."""
    rows = np.atleast_2d(rows)
    real = rows[:, genome.real]
    gated = genome.gates >= 0
    if gated.any():
        off = rows[:, genome.gates[gated]] < 0.5
        real = real.copy()
        real[:, gated] = np.where(off, 0.0, real[:, gated])
    return np.concatenate([real, rows[:, genome.switches]], axis=1)


def genotype_distance(a: np.ndarray, b: np.ndarray, genome: Genome) -> np.ndarray:
    """Chebyshev (max-abs) distance between rows over the expressed evolved genes (rates, fixed entries and
    switched-off units' weights ignored). a (n, K), b (m, K) -> (n, m)."""
    ea, eb = expressed(a, genome), expressed(b, genome)
    return np.abs(ea[:, None, :] - eb[None, :, :]).max(axis=2, initial=0.0)
