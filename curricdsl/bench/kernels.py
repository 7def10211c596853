"""Hand-written kernels the benchmarks use, so they measure the learner without the compiler."""

from numba import njit

from sim.kernel_types import OBSERVE_SIG
from sim.vocabulary import S_FURTHEST, S_GCM, S_GOAL, S_L, S_SHEPHERD


@njit(OBSERVE_SIG, cache=True)
def paper_inputs(frame, obs):
    """The paper's inputs: shepherd-GCM, shepherd-furthest, shepherd-goal, GCM-goal (each / L), and a bias."""
    L = frame[S_L]
    for k in range(2):
        obs[k] = (frame[S_SHEPHERD + k] - frame[S_GCM + k]) / L
        obs[2 + k] = (frame[S_SHEPHERD + k] - frame[S_FURTHEST + k]) / L
        obs[4 + k] = (frame[S_SHEPHERD + k] - frame[S_GOAL + k]) / L
        obs[6 + k] = (frame[S_GCM + k] - frame[S_GOAL + k]) / L
    obs[8] = 1.0
