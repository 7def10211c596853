"""A numba Strömbom (2014) shepherding world: one shepherd, N sheep, batch rollouts. Knows nothing of curricdsl."""

from sim.settings import WorldSettings
from sim.vocabulary import FRAME_SIZE, VOCABULARY, Quantity, slot

__all__ = ["WorldSettings", "VOCABULARY", "FRAME_SIZE", "Quantity", "slot"]
