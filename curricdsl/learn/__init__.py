"""SPANN-R, the learner: networks (network), Pareto ranking (pareto), PDE with ask/tell (pde, operators)."""

from curricdsl.learn.network import NetworkLayout, active_hidden, init_population, spann_policy
from curricdsl.learn.operators import Genome
from curricdsl.learn.pde import PDESettings, PDEState, ask, init, survivor_diversity, tell

__all__ = [
    "NetworkLayout", "active_hidden", "init_population", "spann_policy",
    "Genome", "PDESettings", "PDEState", "init", "ask", "tell", "survivor_diversity",
]
