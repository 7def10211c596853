"""The hierarchy's policy: the curriculum's selector picks which skill network acts, step by step."""

from __future__ import annotations

import numpy as np
from numba import njit

from curricdsl.learn.network import spann_policy
from sim.kernel_types import POLICY_SIG


@njit(POLICY_SIG, cache=True)
def hierarchy_policy(obs, params, action_out):
    """obs[0]: the selector's choice (an index, written by the compiled observe_hierarchy); obs[1:]: the inputs.

    params: [m, K_0 .. K_{m-1}, network row 0 (K_0 values), ..., network row m-1]; the chosen row acts.
    """
    m = int(params[0])
    choice = min(max(int(obs[0]), 0), m - 1)
    start = 1 + m
    for j in range(choice):
        start += int(params[1 + j])
    spann_policy(obs[1:], params[start:start + int(params[1 + choice])], action_out)


def pack_hierarchy(networks: list[np.ndarray]) -> np.ndarray:
    """One params row holding the skill networks in the hierarchy's order (see hierarchy_policy)."""
    sizes = [float(len(n)) for n in networks]
    return np.concatenate([[float(len(networks))], sizes, *networks]).astype(np.float64)
