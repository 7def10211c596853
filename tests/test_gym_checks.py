"""What a learner hands the environments is refused in its own terms (curricdsl/gym/checks.py): before, a wrong
action ended in numpy's `cannot reshape`, a seed past int64 in an OverflowError, and a NaN heading carried the
flock to NaN."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import curricdsl.gym  # noqa: E402
from conftest import ROOT  # noqa: E402
from curricdsl.gym import checks  # noqa: E402
from curricdsl.gym.checks import SEED_LIMIT  # noqa: E402

TUTORIAL = ROOT / "curricula" / "tutorial.curric"
LOW, HIGH = np.array([0.0, 0.0]), np.array([6.0, 1.0])


@pytest.mark.parametrize("action, words", [
    ([1.0], "expected (heading, speed); got an array of shape (1,)"),
    ([1.0, 2.0, 3.0], "shape (3,)"),
    (None, "shape ()"),
    ("ab", "two numbers; got 'ab'"),
    ([np.nan, 0.5], "holds NaN (row 0)"),
])
def test_a_wrong_action_is_refused_in_words(action, words):
    with pytest.raises(ValueError, match=None) as refused:
        checks.actions(action, 1, LOW, HIGH)
    assert words in str(refused.value)


def test_a_batch_of_the_wrong_size_and_a_nan_row_are_named():
    with pytest.raises(ValueError, match=r"expected 3 rows of \(heading, speed\), shape \(3, 2\)"):
        checks.actions(np.zeros((2, 2)), 3, LOW, HIGH)
    bad = np.zeros((3, 2))
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"row 2"):
        checks.actions(bad, 3, LOW, HIGH)


def test_an_action_is_clipped_into_the_box_infinities_too():
    got = checks.actions([[np.inf, -1.0]], 1, LOW, HIGH)
    assert got.shape == (1, 2) and got.tolist() == [[6.0, 0.0]]


@pytest.mark.parametrize("seed", [-1, SEED_LIMIT, 2**70, 1.5, "7", True])
def test_a_seed_outside_int64_or_not_whole_is_refused(seed):
    with pytest.raises(ValueError, match="seed"):
        checks.episode_seed(seed)


def test_the_largest_seeds_are_taken():
    assert checks.episode_seed(np.int64(5)) == 5
    assert checks.episode_seed(SEED_LIMIT - 1) == SEED_LIMIT - 1
    assert checks.last_of_seeds(SEED_LIMIT - 3, 3) == SEED_LIMIT - 3
    with pytest.raises(ValueError, match=f"start at {SEED_LIMIT - 3} or below"):
        checks.last_of_seeds(SEED_LIMIT - 2, 3)


@pytest.mark.parametrize("num_envs", [0, -1, 1.5, "3", True])
def test_a_number_of_environments_that_is_not_a_count_is_refused(num_envs):
    with pytest.raises(ValueError, match="num_envs"):
        checks.environments(num_envs)


def test_the_environments_refuse_before_stepping_the_kernels():
    env = curricdsl.gym.make(TUTORIAL)
    with pytest.raises(ValueError, match="seed must be from 0"):
        env.unwrapped.reset(seed=2**70)
    env.unwrapped.reset(seed=3)
    with pytest.raises(ValueError, match="holds NaN"):
        env.unwrapped.step([np.nan, 0.5])
    assert np.isfinite(env.unwrapped.positions[0]).all()  # the refused step moved nothing
    vec = curricdsl.gym.make_vec(TUTORIAL, 2)
    with pytest.raises(ValueError, match="num_envs is a whole number"):
        curricdsl.gym.make_vec(TUTORIAL, 1.5)
    with pytest.raises(ValueError, match="seeds up to"):
        vec.reset(seed=SEED_LIMIT - 1)
    with pytest.raises(ValueError, match="seed must be from 0"):
        vec.reset(seed=[1, -1])
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="expected 2 rows"):
        vec.step(np.zeros((3, 2)))
