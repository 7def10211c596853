"""SPANN networks: the flat parameter layout, the jitted policy the rollout calls, and the initial population.

One hidden layer of at most H tanh units, each with an on/off switch rho_h (SPANN, Abbass 2003; SPANN-R, Teo
and Abbass 2004; REFERENCE §2). Representation details from REFERENCE §4: zero initial biases, the heading
is atan2 of two outputs mapped into [0, 2*pi), the speed is a sigmoid of a third output.

Flat layout of one params row (float64, K = 2 + H*n_in + H + 3*H + 3 + H + 2 entries):

    [0]                 n_in            number of inputs (fixed, not evolved)
    [1]                 H               number of hidden units, active or not (fixed, not evolved)
    W_in    (H x n_in)  row-major       input-to-hidden weights, W_in[h, j] at 2 + h*n_in + j
    b_hidden (H)                        hidden biases
    W_out   (3 x H)     row-major       hidden-to-output weights; rows: heading x, heading y, speed
    b_out   (3)                         output biases
    rho     (H)                         hidden switches, 0.0 or 1.0; unit h contributes only if rho_h >= 0.5
    [K-2]               crossover rate  self-adapted (SPANN), in [0, 1]
    [K-1]               mutation rate   self-adapted (SPANN), in [0, 1]

Because the row carries its own sizes, one compiled `spann_policy` serves every network shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from curricdsl.learn.operators import Genome
from curricdsl.learn.tanh import tanh_block, tanh_lanes
from sim.kernel_types import POLICY_SIG

OUTPUTS = 3  # heading x, heading y, speed
HEADER = 2  # n_in, H

WEIGHT_INITS = ("normal", "uniform")
SWITCH_INITS = ("random", "all_on")


@dataclass(frozen=True)
class NetworkLayout:
    """Where each part of a network lives in its flat params row (see the module docstring)."""

    n_in: int
    hidden: int

    def __post_init__(self):
        if self.n_in < 1 or self.hidden < 1:
            raise ValueError(f"a network needs n_in >= 1 and hidden >= 1, got {self.n_in}, {self.hidden}")

    @property
    def w_in(self) -> slice:
        return slice(HEADER, HEADER + self.hidden * self.n_in)

    @property
    def b_hidden(self) -> slice:
        start = self.w_in.stop
        return slice(start, start + self.hidden)

    @property
    def w_out(self) -> slice:
        start = self.b_hidden.stop
        return slice(start, start + OUTPUTS * self.hidden)

    @property
    def b_out(self) -> slice:
        start = self.w_out.stop
        return slice(start, start + OUTPUTS)

    @property
    def switches(self) -> slice:
        start = self.b_out.stop
        return slice(start, start + self.hidden)

    @property
    def crossover_rate(self) -> int:
        return self.switches.stop

    @property
    def mutation_rate(self) -> int:
        return self.switches.stop + 1

    @property
    def size(self) -> int:
        """K, the length of one params row."""
        return self.switches.stop + 2

    def genome(self, weight_limit: float | None = None) -> Genome:
        """What PDE may change: the weights and biases (real; unbounded, or within +-weight_limit), the
        switches, the two rates. A hidden unit's input weights, bias and output weights are gated by its
        switch (they are not expressed while it is off); the output biases always are."""
        real = np.arange(HEADER, self.switches.start)
        switches = np.arange(self.switches.start, self.switches.stop)
        h = np.arange(self.hidden)
        gate = np.full(self.size, -1, dtype=np.int64)
        gate[self.w_in] = np.repeat(switches, self.n_in)  # W_in row h
        gate[self.b_hidden] = switches
        gate[self.w_out] = np.tile(switches[h], OUTPUTS)  # W_out column h
        limit = np.inf if weight_limit is None else float(weight_limit)
        return Genome.make(self.size, real, switches, self.crossover_rate, self.mutation_rate,
                           -limit, limit, gates=gate[real])

    def unpack(self, row: np.ndarray) -> dict[str, np.ndarray]:
        """The parts of one params row as named arrays (views), matrices in their (rows, columns) shape."""
        return {
            "w_in": row[self.w_in].reshape(self.hidden, self.n_in),
            "b_hidden": row[self.b_hidden],
            "w_out": row[self.w_out].reshape(OUTPUTS, self.hidden),
            "b_out": row[self.b_out],
            "switches": row[self.switches],
            "crossover_rate": row[self.crossover_rate],
            "mutation_rate": row[self.mutation_rate],
        }


def init_population(
    rng: np.random.Generator,
    layout: NetworkLayout,
    population: int,
    weight_init: str = "normal",
    switch_init: str = "random",
) -> np.ndarray:
    """Draw a (population, K) float64 array of networks.

    Weights: `weight_init="normal"` draws N(0, 1), our reading of the paper's "between -1 and 1 according to a
    normal distribution" (unit standard deviation, not truncated); "uniform" draws U(-1, 1). Biases start at
    zero (REFERENCE §4: random biases dominate an atan2 heading). Switches: "random" draws each rho_h from
    Bernoulli(1/2), "all_on" starts with every unit active. Rates: U(0, 1) (SPANN).
    """
    if weight_init not in WEIGHT_INITS:
        raise ValueError(f"weight_init must be one of {WEIGHT_INITS}, got {weight_init!r}")
    if switch_init not in SWITCH_INITS:
        raise ValueError(f"switch_init must be one of {SWITCH_INITS}, got {switch_init!r}")
    pop = np.zeros((population, layout.size), dtype=np.float64)
    pop[:, 0] = layout.n_in
    pop[:, 1] = layout.hidden
    for part in (layout.w_in, layout.w_out):
        shape = (population, part.stop - part.start)
        pop[:, part] = rng.standard_normal(shape) if weight_init == "normal" else rng.uniform(-1.0, 1.0, shape)
    if switch_init == "random":
        pop[:, layout.switches] = (rng.random((population, layout.hidden)) < 0.5).astype(np.float64)
    else:
        pop[:, layout.switches] = 1.0
    pop[:, layout.crossover_rate] = rng.random(population)
    pop[:, layout.mutation_rate] = rng.random(population)
    return pop


def active_hidden(population: np.ndarray, layout: NetworkLayout) -> np.ndarray:
    """The number of active hidden units of each network, (P,) int64: SPANN's second objective (minimised)."""
    return (np.atleast_2d(population)[:, layout.switches] >= 0.5).sum(axis=1).astype(np.int64)


def policy_key(row: np.ndarray, layout: NetworkLayout) -> bytes:
    """Every gene spann_policy reads, as bytes: the header, which hidden units are on, and the weights and
    biases of those units and of the outputs. Two networks with one key give the same action for every
    observation, bit for bit (the same products summed in the same order), so with fixed training starts the
    same fitness: a child whose changes fell only on switched-off units is its parent again."""
    on = ~(row[layout.switches] < 0.5)  # spann_policy skips a unit whose switch is below 0.5 (NaN included)
    w_in = row[layout.w_in].reshape(layout.hidden, layout.n_in)
    w_out = row[layout.w_out].reshape(OUTPUTS, layout.hidden)
    return b"".join(a.tobytes() for a in (row[:HEADER], on, w_in[on], row[layout.b_hidden][on], w_out[:, on],
                                          row[layout.b_out]))


@njit(cache=True)
def heading_from_xy(x, y):
    """atan2(y, x) shifted from (-pi, pi] into [0, 2*pi); exactly 2*pi (rounding of tiny negatives) maps to 0."""
    theta = math.atan2(y, x)
    if theta < 0.0:
        theta += 2.0 * math.pi
        if theta >= 2.0 * math.pi:
            theta = 0.0
    return theta


TWO_PI = 2.0 * math.pi


@njit(cache=True)
def turned(heading, turn):
    """(heading + turn) in [0, 2*pi): a heading in a frame turned by `turn` as a heading in the world."""
    return _wrapped(heading + turn)


@njit(cache=True, inline="always")
def _wrapped(h):
    """h % 2pi (then 2pi itself as 0), as Python's float % computes it: fmod, then the sign of 2pi. Without the
    fmod, a library call that cost a sixth of a network's step, where h lies within one turn of [0, 2pi), as a
    turned heading does: there fmod(h) is h, or h - 2pi exactly (Sterbenz), and a negative remainder takes
    + 2pi. Zeros (either sign) and the rest take the % itself."""
    if 0.0 < h < TWO_PI:
        m = h
    elif TWO_PI <= h < 2.0 * TWO_PI:
        m = h - TWO_PI
    elif -TWO_PI < h < 0.0:
        m = h + TWO_PI
    else:
        m = h % TWO_PI
    return 0.0 if m >= TWO_PI else m


@njit(cache=True)
def sigmoid(x):
    """1 / (1 + exp(-x)), written to stay finite for large |x|."""
    if x >= 0.0:
        return 1.0 / (1.0 + math.exp(-x))
    e = math.exp(x)
    return e / (1.0 + e)


@njit(cache=True, inline="always")
def _padded(units):
    """units rounded up to whole SIMD vectors of the tanh (eight doubles)."""
    return (units + 7) // 8 * 8


@njit(cache=True, inline="always")
def _activation(obs, params, n_in, w_in, b_hidden, h):
    """Hidden unit h's input: its bias plus its weighted inputs, summed in input order."""
    a = params[b_hidden + h]
    row = w_in + h * n_in
    for j in range(n_in):
        a += params[row + j] * obs[j]
    return a


@njit(cache=True, inline="always")
def _add_unit(params, w_out, hidden, h, z, ox, oy, os_):
    """The three outputs with hidden unit h's activation z added, through its output weights."""
    return (ox + params[w_out + h] * z, oy + params[w_out + hidden + h] * z,
            os_ + params[w_out + 2 * hidden + h] * z)


# no reference counting (numba's internal _nrt=False: it allocates nothing): handing action_out to tanh_block
# otherwise costs two atomic operations a call
@njit(POLICY_SIG, cache=True, _nrt=False)
def spann_policy(obs, params, action_out):
    """The network's action for one observation: writes heading in [0, 2*pi) and speed in (0, 1).

    obs: (>= n_in,) inputs already scaled by the observation kernel; params: (K,) one row in the module's
    layout; action_out: (>= 2,) written in place, and what lies past its first two entries is scratch: with
    room for the active units (the rollout's ACTION_SIZE), their tanh runs in SIMD lanes, all at once
    (curricdsl.learn.tanh), else one by one; the same bits. Hidden activation tanh; heading = atan2(y, x) of
    outputs 0 (x) and 1 (y), shifted into [0, 2*pi); speed = sigmoid(output 2).
    """
    n_in = int(params[0])
    hidden = int(params[1])
    w_in = HEADER
    b_hidden = w_in + hidden * n_in
    w_out = b_hidden + hidden
    b_out = w_out + OUTPUTS * hidden
    rho = b_out + OUTPUTS
    ox = params[b_out]
    oy = params[b_out + 1]
    os_ = params[b_out + 2]
    if action_out.shape[0] >= 2 + _padded(hidden):
        m = 2  # the active units' activations, then their tanh, from action_out[2] on (NaN switches are on)
        for h in range(hidden):
            if not params[rho + h] < 0.5:
                action_out[m] = _activation(obs, params, n_in, w_in, b_hidden, h)
                m += 1
        end = 2 + _padded(m - 2)
        for q in range(m, end):  # whole vectors: the lanes past the last unit compute tanh(0), unused
            action_out[q] = 0.0
        tanh_block(action_out, 2, end)
        m = 2
        for h in range(hidden):
            if not params[rho + h] < 0.5:
                ox, oy, os_ = _add_unit(params, w_out, hidden, h, action_out[m], ox, oy, os_)
                m += 1
    else:
        for h in range(hidden):
            if not params[rho + h] < 0.5:
                z = tanh_lanes(_activation(obs, params, n_in, w_in, b_hidden, h))
                ox, oy, os_ = _add_unit(params, w_out, hidden, h, z, ox, oy, os_)
    heading = heading_from_xy(ox, oy)
    # a framed entry's observe writes its angle in the slot past the inputs (the rollout keeps one): the
    # heading was given in the learner's frame and is turned back into the world's; 0 leaves it as it is
    if obs.shape[0] > n_in and obs[n_in] != 0.0:
        heading = turned(heading, obs[n_in])
    action_out[0] = heading
    action_out[1] = sigmoid(os_)


@njit(cache=True)
def policy_batch(obs, population, actions_out):
    """Apply `spann_policy` to every (network, observation) pair: obs (M, n_in), population (P, K),
    actions_out (P, M, 2). A convenience for tests and plots; the rollout calls `spann_policy` itself."""
    for p in range(population.shape[0]):
        for m in range(obs.shape[0]):
            spann_policy(obs[m], population[p], actions_out[p, m])
