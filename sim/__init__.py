"""A numba Strömbom (2014) shepherding world: one shepherd, N sheep, batch rollouts. Knows nothing of curricdsl."""

from pathlib import Path

from sim.numba_cache import key_numba_cache

key_numba_cache(Path(__file__).parent)  # before any kernel is decorated (sim.numba_cache says why)

__all__ = ["WorldSettings", "VOCABULARY", "FRAME_SIZE", "Quantity", "slot"]


def __getattr__(name: str):
    # imported when first asked for, so that `import sim` (which every curricdsl import does, for the cache
    # above) does not load pydantic and numpy
    if name == "WorldSettings":
        from sim.settings import WorldSettings

        return WorldSettings
    if name in ("VOCABULARY", "FRAME_SIZE", "Quantity", "slot"):
        from sim import vocabulary

        return getattr(vocabulary, name)
    raise AttributeError(f"module 'sim' has no attribute {name!r}")
