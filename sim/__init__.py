"""A numba Strömbom (2014) shepherding world: one shepherd, N sheep, batch rollouts. Knows nothing of curricdsl."""

from pathlib import Path

from sim.numba_cache import key_numba_cache

key_numba_cache(Path(__file__).parent)  # before any kernel is decorated (sim.numba_cache says why)

from sim.settings import WorldSettings  # noqa: E402
from sim.vocabulary import FRAME_SIZE, VOCABULARY, Quantity, slot  # noqa: E402

__all__ = ["WorldSettings", "VOCABULARY", "FRAME_SIZE", "Quantity", "slot"]
