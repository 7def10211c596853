"""What a learner hands the environments, checked in its own terms before it reaches the numba kernels.

A wrong action or seed used to end inside numpy or numba: `cannot reshape array of size 3 into shape (2,)`, an
OverflowError for a seed past int64, and a NaN heading stepped the whole flock to NaN. Each is a ValueError
here that says what was given and what is expected (a Gymnasium learner's own bug, so an exception, not exit 2).
"""

from __future__ import annotations

import numbers

import numpy as np

SEED_LIMIT = 2**63 - 1  # episode seeds are int64 in the kernels; an unseeded reset draws them from [0, SEED_LIMIT)


def actions(value, count: int, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """`count` actions (heading, speed) as a (count, 2) array clipped into the box [low, high]."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"an action is (heading, speed), two numbers; got {value!r}") from None
    if array.size != 2 * count:
        wanted = "(heading, speed)" if count == 1 else f"{count} rows of (heading, speed), shape ({count}, 2)"
        raise ValueError(f"expected {wanted}; got an array of shape {array.shape}")
    array = array.reshape(count, 2)
    if np.isnan(array).any():
        raise ValueError(f"an action holds NaN (row {int(np.isnan(array).any(axis=1).argmax())}): a NaN heading or "
                         "speed would carry the whole flock to NaN; give numbers (infinities are clipped into the box)")
    return np.clip(array, low, high)


def episode_seed(seed) -> int:
    """A seed given to reset: a whole number in [0, SEED_LIMIT)."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise ValueError(f"a seed is a whole number, got {seed!r} ({type(seed).__name__})")
    if not 0 <= int(seed) < SEED_LIMIT:
        raise ValueError(f"a seed must be from 0 to {SEED_LIMIT - 1} (episode seeds are int64), got {seed}")
    return int(seed)


def last_of_seeds(first: int, count: int) -> int:
    """`first`, once the last of the seeds first, first + 1, ..., first + count - 1 is known to be in range."""
    if first + count - 1 >= SEED_LIMIT:
        raise ValueError(f"seed {first} gives {count} environments the seeds up to {first + count - 1}, past "
                         f"{SEED_LIMIT - 1} (episode seeds are int64); start at {SEED_LIMIT - count} or below")
    return first


def environments(num_envs) -> int:
    """The number of environments of a vector env: a whole number, at least 1."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, numbers.Integral):
        raise ValueError(f"num_envs is a whole number, got {num_envs!r} ({type(num_envs).__name__})")
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")
    return int(num_envs)
