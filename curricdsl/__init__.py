"""curricdsl: curricula for reinforcement learners, written as Dick-and-Carey steps and compiled to numba kernels."""

__version__ = "0.1.0"
