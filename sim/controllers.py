"""Hand-written controllers, usable in a rollout like any learnt one: Strömbom's expert and a random walker.

A controller is an observation kernel plus a policy kernel (signatures in sim.kernel_types). Both ship
here with `observe_frame`, which hands the policy the whole feature frame.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from sim.kernel_types import OBSERVE_SIG, POLICY_SIG
from sim.settings import WorldSettings
from sim.vocabulary import (
    S_COLLECT, S_DRIVE, S_FN, S_FURTHEST_DIST, S_NEAREST, S_RA, S_SHEPHERD, S_T,
)
from sim.world import TWO_PI

# Parameters of the expert policy (one row of `params`).
EXPERT_STOP_FACTOR, EXPERT_SLOWDOWN, EXPERT_DELTA_S = 0, 1, 2


@njit(OBSERVE_SIG, cache=True)
def observe_frame(frame, obs):
    """The observation is the feature frame itself (for controllers that read named quantities)."""
    for k in range(frame.shape[0]):
        obs[k] = frame[k]


@njit(POLICY_SIG, cache=True)
def strombom_policy(frame, params, action):
    """Strömbom's shepherd: collect the furthest sheep, or drive once every sheep is within f_N of the GCM.

    It heads for the driving point P_d when the furthest sheep is within f_N of the GCM, else for the
    collecting point P_c, at full speed; within expert_stop_factor * r_a of any sheep it stops, or with
    expert_slowdown set it moves only 0.3 r_a per step. params = [stop_factor, slowdown (0/1), delta_s].
    """
    if frame[S_FURTHEST_DIST] <= frame[S_FN]:
        tx, ty = frame[S_DRIVE], frame[S_DRIVE + 1]
    else:
        tx, ty = frame[S_COLLECT], frame[S_COLLECT + 1]
    action[0] = math.atan2(ty - frame[S_SHEPHERD + 1], tx - frame[S_SHEPHERD]) % TWO_PI
    action[1] = 1.0
    if frame[S_NEAREST] < params[EXPERT_STOP_FACTOR] * frame[S_RA]:
        if params[EXPERT_SLOWDOWN] > 0.5:
            action[1] = min(1.0, 0.3 * frame[S_RA] / params[EXPERT_DELTA_S])
        else:
            action[1] = 0.0


@njit(cache=True)
def _mix64(x):
    """splitmix64's finaliser: a well-spread 64-bit hash of x."""
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


@njit(POLICY_SIG, cache=True)
def random_policy(frame, params, action):
    """A random walker: a fresh uniform heading every step at full speed, hashed from (params[0], t).

    Hashing instead of drawing keeps it deterministic across threads; params = [seed].
    """
    key = np.uint64(int(params[0])) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(int(frame[S_T]))
    action[0] = (_mix64(key) >> np.uint64(11)) * (1.0 / 9007199254740992.0) * TWO_PI
    action[1] = 1.0


def expert_params(world: WorldSettings) -> np.ndarray:
    """The one-row params array of the expert for these world settings."""
    return np.array([[world.expert_stop_factor, float(world.expert_slowdown), world.delta_s]])


def random_params(seed: int, count: int = 1) -> np.ndarray:
    """`count` rows of random-walker params, one seed each."""
    return (np.arange(count, dtype=np.float64) + float(seed)).reshape(count, 1)
