"""`curricc bench gym`: steps per second of the Gymnasium environments beside the sim's own batch rollout.

Three ways to run the same episodes of the shipped curriculum's driving skill (drive on drive_env) with the
same fixed action: the single environment stepped from a Python loop, the vector environment (one numba call
per step for the whole batch), and sim.rollout.rollout (the whole episode inside numba, no Python per step).
Every way runs every step of every episode; the best of --repeat timings is kept.
"""

from __future__ import annotations

import time
from pathlib import Path

from curricdsl.commands.counts import count

DESCRIPTION = ("steps per second: the Gymnasium env stepped from a Python loop, the vector env (one numba call "
               "per batch step) and the sim's own batch rollout, on the shipped curriculum's driving skill")
SHIPPED = Path(__file__).resolve().parents[2] / "curricula" / "shepherding.curric"
ACTION = (0.75, 1.0)  # heading (radians) and speed: away from the goal, so no episode passes early


def add_arguments(parser) -> None:
    parser.add_argument("--curriculum", default=str(SHIPPED), help="the curriculum (default: the shipped one)")
    parser.add_argument("--skill", default="driving", help="the skill whose formative line is run (default driving)")
    parser.add_argument("--episodes", type=count(), default=16, help="episodes of the vector env and rollout batch")
    parser.add_argument("--steps", type=count(), default=None, help="steps per episode (default: the assessment's)")
    parser.add_argument("--repeat", type=count(), default=3, help="timed repeats; the best is kept (default 3)")


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _single(env, steps: int, action) -> None:
    env.reset(seed=0)
    for _ in range(steps):
        env.step(action)


def _vector(envs, steps: int, actions) -> None:
    envs.reset(seed=0)
    for _ in range(steps):
        envs.step(actions)


def run(args) -> dict:
    import numba
    import numpy as np
    from numba import njit

    import curricdsl.gym
    from sim.kernel_types import POLICY_SIG
    from sim.rollout import rollout
    from sim.starts import draw_episodes

    @njit(POLICY_SIG)
    def fixed(obs, params, action):
        action[0] = params[0]
        action[1] = params[1]

    env = curricdsl.gym.make(args.curriculum, skill=args.skill)
    task = env.unwrapped.task
    T = min(args.steps or task.steps, task.steps)
    E = max(1, args.episodes)
    envs = curricdsl.gym.make_vec(args.curriculum, num_envs=E, skill=args.skill)
    action = np.array(ACTION)
    actions = np.tile(action, (E, 1))
    batch = draw_episodes(task.world, task.spec.sheep, task.spec.shepherd, np.arange(E), task.steps)

    def batch_rollout():
        rollout(task.world, batch, task.observe, fixed, action[None, :], task.reward, task.passes,
                n_obs=task.n_obs, stop_on_pass=False)

    _single(env, 2, action)  # compile or load every kernel outside the timings
    _vector(envs, 2, actions)
    batch_rollout()
    single = T / _best(lambda: _single(env, T, action), args.repeat)
    vector = E * T / _best(lambda: _vector(envs, T, actions), args.repeat)
    sim = E * task.steps / _best(batch_rollout, args.repeat)
    figures = {
        "curriculum": str(args.curriculum), "skill": task.skill, "instruction": task.instruction,
        "assessment": task.spec.name, "N": task.world.N, "episodes": E, "steps": T, "threads": numba.get_num_threads(),
        "single_env_steps_per_s": single, "vector_env_steps_per_s": vector, "rollout_steps_per_s": sim,
        "vector_over_single": vector / single, "rollout_over_vector": sim / vector, "rollout_over_single": sim / single,
    }
    if not args.json:
        _print(figures)
    return figures


def _print(f: dict) -> None:
    print(f"{Path(f['curriculum']).name}: {f['skill']} with {f['instruction']} on {f['assessment']}, N = {f['N']}, "
          f"{f['steps']} steps, {f['threads']} threads")
    print(f"{'way':<36}{'steps/s':>12}")
    print(f"{'single env, Python loop':<36}{f['single_env_steps_per_s']:>12,.0f}")
    print(f"{'vector env, ' + str(f['episodes']) + ' episodes':<36}{f['vector_env_steps_per_s']:>12,.0f}")
    print(f"{'sim batch rollout, ' + str(f['episodes']) + ' episodes':<36}{f['rollout_steps_per_s']:>12,.0f}")
    print(f"vector / single {f['vector_over_single']:.1f}x; rollout / vector {f['rollout_over_vector']:.1f}x; "
          f"rollout / single {f['rollout_over_single']:.1f}x")
