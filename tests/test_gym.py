"""The Gymnasium environments against curricc's own rollouts: the same episode for a seed, step by step, bit for
bit (frames, rewards, the pass test, the step limit, a non-finite reward); the contract checker; the vector
environment's batch and autoreset; registration with gymnasium.make."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from numba import njit  # noqa: E402

import curricdsl.gym  # noqa: E402
from curricdsl.compiler import build  # noqa: E402
from curricdsl.errors import UsageError  # noqa: E402
from curricdsl.learn.network import NetworkLayout, heading_from_xy, init_population, spann_policy  # noqa: E402
from sim.kernel_types import POLICY_SIG  # noqa: E402
from sim.rollout import rollout  # noqa: E402
from sim.starts import draw_episodes  # noqa: E402

CURRICULUM = Path(__file__).parent / "data" / "gym.curric"


@njit(POLICY_SIG, cache=True)
def towards_flock(obs, params, action):
    """Head for the flock's centre (obs[0:2] = (shepherd - gcm) / L) at speed params[0]."""
    action[0] = heading_from_xy(-obs[0], -obs[1])
    action[1] = params[0]


def spann_params(n_obs: int, seed: int) -> np.ndarray:
    return init_population(np.random.default_rng(seed), NetworkLayout(n_in=n_obs, hidden=4), 1)[0]


@pytest.fixture(scope="module")
def compiled():
    return build(CURRICULUM)


def reference(compiled, instruction, assessment, policy, params, seed):
    """curricc's own rollout of episode `seed`, recorded frame by frame."""
    spec = compiled.assessment(assessment)
    batch = draw_episodes(compiled.world, spec.sheep, spec.shepherd, [seed], spec.steps)
    return rollout(compiled.world, batch, compiled.observe, policy, params[None, :], compiled.reward(instruction),
                   compiled.passes(assessment), n_obs=compiled.n_obs, record=True, parallel=False)


# (instruction, assessment, policy, params, how the rollout must end)
CASES = {
    "passes": ("drive", "near_env", towards_flock, lambda n: np.array([1.0]), "passed"),
    "step limit": ("drive", "far_env", spann_policy, lambda n: spann_params(n, 4), "truncated"),
    "non-finite": ("spiky", "near_env", spann_policy, lambda n: spann_params(n, 5), "nonfinite"),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("seed", [7, 10_000_003])
def test_reset_seed_replays_the_rollout_of_that_seed(compiled, case, seed):
    instruction, assessment, policy, make_params, ending = CASES[case]
    params = make_params(compiled.n_obs)
    ref = reference(compiled, instruction, assessment, policy, params, seed)
    env = curricdsl.gym.make(CURRICULUM, skill="driving", instruction=instruction, assessment=assessment)
    obs, info = env.reset(seed=seed)
    assert info["episode_seed"] == seed and not info["passed"]
    assert np.array_equal(env.unwrapped.frame, ref.frames[0, 0])
    total, action, t = 0.0, np.zeros(2), 0
    terminated = truncated = False
    while not (terminated or truncated):
        policy(np.ascontiguousarray(obs), params, action)
        obs, reward, terminated, truncated, info = env.step(action)
        t += 1
        assert info["t"] == t
        assert np.array_equal(env.unwrapped.frame, ref.frames[0, t]), f"frame {t} differs"
        if math.isfinite(reward):
            assert sum(info["rules"].values()) == pytest.approx(reward, rel=1e-12, abs=1e-12)
            total += reward
    assert t == ref.steps[0, 0]
    assert total == ref.fitness[0, 0]  # the same sum in the same order: bit for bit
    assert terminated == bool(ref.passed[0, 0]) == (ending == "passed")
    assert info["nonfinite"] == (ref.nonfinite[0, 0] == t) == (ending == "nonfinite")
    assert truncated == (ending != "passed")
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(action)


def test_the_contract_checker_passes():
    from gymnasium.utils.env_checker import check_env

    env = curricdsl.gym.make(CURRICULUM)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.unwrapped.rule_names == ("approach", "deliver", "rule 3")


def test_actions_outside_the_act_ranges_are_clipped_into_them():
    env = curricdsl.gym.make(CURRICULUM, assessment="far_env").unwrapped
    env.reset(seed=1)
    env.step(np.array([7.0, 3.0]))
    clipped = env.frame
    env.reset(seed=1)
    env.step(np.array([2 * math.pi, 1.0]))
    assert np.array_equal(clipped, env.frame)


def test_the_vector_env_steps_the_rollouts_batch(compiled):
    E, base = 5, 40
    envs = curricdsl.gym.make_vec(CURRICULUM, num_envs=E, instruction="drive", assessment="near_env")
    assert envs.observation_space.shape == (E, compiled.n_obs) and envs.action_space.shape == (E, 2)
    speeds = np.linspace(0.4, 1.0, E)  # some pass sooner than others
    refs = [reference(compiled, "drive", "near_env", towards_flock, np.array([v]), base + e)
            for e, v in enumerate(speeds)]
    obs, info = envs.reset(seed=base)
    assert list(info["episode_seed"]) == list(range(base, base + E))
    totals, ended, actions = np.zeros(E), np.zeros(E, dtype=bool), np.zeros((E, 2))
    restarted = np.zeros(E, dtype=bool)
    for t in range(1, 83):  # the step limit is 80: every episode ends and restarts
        for e in range(E):
            towards_flock(np.ascontiguousarray(obs[e]), np.array([speeds[e]]), actions[e])
        previous_end = ended.copy()
        obs, rewards, terminated, truncated, info = envs.step(actions)
        for e in range(E):
            if previous_end[e]:  # next-step autoreset: reward 0, a new episode from frame 0
                if not restarted[e]:
                    assert rewards[e] == 0 and info["t"][e] == 0 and info["episode_seed"][e] != base + e
                    restarted[e] = True
                continue
            totals[e] += rewards[e]
            if terminated[e] or truncated[e]:
                ended[e] = True
                assert t == refs[e].steps[0, 0] and terminated[e] == refs[e].passed[0, 0]
                assert totals[e] == refs[e].fitness[0, 0]
        if restarted.all():
            break
    assert ended.all() and restarted.all()


def test_a_list_of_seeds_gives_every_environment_the_same_episode():
    envs = curricdsl.gym.make_vec(CURRICULUM, num_envs=3, instruction="drive", assessment="near_env")
    obs, info = envs.reset(seed=[9, 9, 9])
    assert (obs == obs[0]).all() and list(info["episode_seed"]) == [9, 9, 9]
    single = curricdsl.gym.make(CURRICULUM, instruction="drive", assessment="near_env")
    assert np.array_equal(single.reset(seed=9)[0], obs[0])


def test_gymnasium_make_finds_the_environment_by_name():
    env = gymnasium.make("curricdsl.gym:curricdsl/Curriculum-v0", curriculum=str(CURRICULUM), skill="driving")
    assert env.unwrapped.task.instruction == "drive" and env.unwrapped.task.spec.name == "near_env"
    first = env.reset(seed=3)[0]
    env.reset()  # an unseeded reset draws its episode from the generator seeded at 3
    assert np.array_equal(env.reset(seed=3)[0], first)


@pytest.mark.parametrize("kwargs, words", [({"skill": "herding"}, "does not train a skill named 'herding'"),
                                           ({"instruction": "push"}, "does not train with 'push'"),
                                           ({"assessment": "nowhere"}, "no assessment 'nowhere'")])
def test_a_wrong_name_is_a_clear_error(kwargs, words):
    with pytest.raises(UsageError, match=words):
        curricdsl.gym.make(CURRICULUM, **kwargs)
