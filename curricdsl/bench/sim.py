"""`curricc bench sim`: microseconds per world step and batch throughput, beside the plain-numpy reference."""

from __future__ import annotations

import time

from curricdsl.commands.counts import count, max_sheep

DESCRIPTION = ("microseconds per step for N = 10, 20, 50, 100, 200 (n = 0.6 N; N = 20, n = 12 is the shipped "
               "curriculum's size) on one thread, batch throughput on all cores, each against the plain-numpy "
               "reference step measured in the same run")


def add_arguments(parser) -> None:
    parser.add_argument("--sizes", type=count(1, max_sheep), nargs="+", default=[10, 20, 50, 100, 200], help="flock sizes N")
    parser.add_argument("--steps", type=count(), default=2000, help="steps per timed episode (default 2000)")
    parser.add_argument("--episodes", type=count(), default=16, help="episodes in the batch measurement (default 16)")


def neighbours(N: int) -> int:
    """n = 0.6 N, above the 0.53 N where Strömbom's expert always herds (N = 20: the shipped n = 12)."""
    return min(N - 1, max(1, round(0.6 * N)))


def _timed(fn, repeat: int = 3) -> float:
    """Best wall time of `repeat` calls: the least disturbed by the other load on a shared machine."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _reference_step_seconds(world, batch, reps: int) -> float:
    import numpy as np

    from sim import reference

    w = world.packed()
    A, S = batch.sheep0[0].copy(), batch.shepherd0[0].copy()
    H = np.zeros_like(A)
    t0 = time.perf_counter()
    for t in range(reps):
        A, H = reference.sheep_step(A, H, S, w, batch.sheep_noise[0, t])
        S = reference.shepherd_step(S, 0.5, 1.0, batch.shepherd_noise[0, t], w)
        reference.frame(A, S, 0.5, 1.0, t + 1, batch.steps, w)
    return (time.perf_counter() - t0) / reps


def _measure(N: int, steps: int, episodes: int) -> dict:
    import numba
    import numpy as np

    from sim.controllers import expert_params, observe_frame, strombom_policy
    from sim.criteria import never, zero_reward
    from sim.rollout import rollout
    from sim.settings import WorldSettings
    from sim.starts import Clustered, ShepherdAt, draw_episodes

    n = neighbours(N)
    world = WorldSettings(N=N, n=n)
    # a flock clustered within r_s of the shepherd, so every sheep runs the full update (the costly case)
    sheep, shepherd = Clustered(centre=(75.0, 75.0), radius=2.0 * N ** 0.5), ShepherdAt(point=(60.0, 60.0))
    params = expert_params(world)
    one = draw_episodes(world, sheep, shepherd, [0], steps)
    many = draw_episodes(world, sheep, shepherd, np.arange(episodes), steps)

    def run(batch, parallel):
        return rollout(world, batch, observe_frame, strombom_policy, params, zero_reward, never,
                       stop_on_pass=False, parallel=parallel)

    run(one, False)  # compile / load from cache outside the timing
    run(many, True)
    single = _timed(lambda: run(one, False)) / steps
    # the reference steps through the episode's own noise, so it can time no more steps than the episode has
    reference = _reference_step_seconds(world, one, reps=min(steps, max(2, 2000 // N)))
    threads = numba.get_num_threads()
    all_cores = _timed(lambda: run(many, True), repeat=2)
    numba.set_num_threads(1)
    try:
        one_core = _timed(lambda: run(many, True), repeat=2)
    finally:
        numba.set_num_threads(threads)
    sheep_steps = N * steps * episodes
    return {
        "N": N,
        "n": n,
        "us_per_step": single * 1e6,
        "reference_us_per_step": reference * 1e6,
        "speedup_vs_reference": reference / single,
        "batch_sheep_steps_per_s": sheep_steps / all_cores,
        "batch_speedup_vs_reference": (sheep_steps / all_cores) / (N / reference),
        "threads": threads,
        "scaling_all_vs_one_thread": one_core / all_cores,
    }


def run(args) -> dict:
    rows = [_measure(N, args.steps, args.episodes) for N in args.sizes]
    figures = {"rows": rows, "steps": args.steps, "episodes": args.episodes}
    if not args.json:
        from rich.console import Console
        from rich.table import Table

        table = Table(title="curricc bench sim (best of repeats; reference = sim.reference, plain numpy)")
        for col in ("N", "n", "µs/step", "reference µs/step", "ratio", "batch sheep-steps/s", "batch ratio",
                    "threads", "scaling"):
            table.add_column(col, justify="right")
        for r in rows:
            table.add_row(str(r["N"]), str(r["n"]), f"{r['us_per_step']:.2f}", f"{r['reference_us_per_step']:.0f}",
                          f"{r['speedup_vs_reference']:.0f}x", f"{r['batch_sheep_steps_per_s']:.3g}",
                          f"{r['batch_speedup_vs_reference']:.0f}x", str(r["threads"]),
                          f"{r['scaling_all_vs_one_thread']:.2f}x")
        Console().print(table)
    return figures
