"""SPANN-R, the learner: networks (network), Pareto ranking (pareto), PDE with ask/tell (pde, operators)."""

from curricdsl.learn.network import NetworkLayout, active_hidden, init_population, spann_policy
from curricdsl.learn.operators import REPAIRS, Genome
from curricdsl.learn.pde import (
    PDESettings,
    PDEState,
    ask,
    init,
    spann_objectives,
    state_arrays,
    state_from_arrays,
    survivor_diversity,
    tell,
)

__all__ = [
    "NetworkLayout", "active_hidden", "init_population", "spann_policy",
    "Genome", "REPAIRS", "PDESettings", "PDEState", "init", "ask", "tell", "spann_objectives",
    "state_arrays", "state_from_arrays", "survivor_diversity",
]
