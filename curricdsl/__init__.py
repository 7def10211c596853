"""curricdsl: curricula for reinforcement learners, written as Dick-and-Carey steps and compiled to numba kernels."""

from importlib.util import find_spec
from pathlib import Path

from curricdsl.caches import key_numba_cache

__version__ = "0.1.0"

# the hand-written kernels here inline the world's (curricdsl.gym) or are called by its rollouts, and generated
# kernels call them: key numba's cache by the sources of both, before any is decorated (sim.numba_cache says why)
_here = Path(__file__).parent
key_numba_cache(Path(find_spec("sim").origin).parent, *(_here / d for d in ("learn", "gym", "bench", "compiler/emit.py")))
