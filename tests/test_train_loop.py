"""The evolutionary loop on a problem with a known answer: it learns, is deterministic, and resumes exactly."""

from __future__ import annotations

import numpy as np
import pytest

from curricdsl.learn.loop import held_out, held_out_seeds, train, training_seeds
from curricdsl.learn.network import init_population
from curricdsl.learn.problem import TrainSettings
from curricdsl.learn.runstore import RunStore
from problems import reach_goal_problem

SMALL = dict(population=20, generations=20, parents=6, hidden=4, episodes=6, seed=3)


def test_learns_to_walk_to_the_goal():
    problem = reach_goal_problem()
    result = train(problem, TrainSettings(**SMALL))
    first, last = result.history[0], result.history[-1]
    # heading straight to the goal earns the start distance (28 to 71) less the pass radius of 3
    assert last["fitness_max"] > 25
    assert last["fitness_max"] > first["fitness_mean"] + 20
    report = held_out(problem, result.best, seed=3)
    assert report["pass_rate"] >= 0.8 and report["success"]


def test_same_seed_same_history_and_other_seed_differs():
    problem = reach_goal_problem()
    a = train(problem, TrainSettings(**SMALL | {"generations": 4}))
    b = train(problem, TrainSettings(**SMALL | {"generations": 4}))
    c = train(problem, TrainSettings(**SMALL | {"generations": 4, "seed": 4}))
    strip = lambda h: [{k: v for k, v in r.items() if not k.endswith("seconds")} for r in h]  # noqa: E731
    assert strip(a.history) == strip(b.history)
    np.testing.assert_array_equal(a.best, b.best)
    assert strip(a.history) != strip(c.history)


def test_same_history_across_thread_counts():
    import numba

    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL | {"generations": 3})
    full = train(problem, settings)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = train(problem, settings)
    finally:
        numba.set_num_threads(threads)
    np.testing.assert_array_equal(full.best, one.best)


def test_interrupted_run_resumes_to_the_uninterrupted_result(tmp_path):
    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL | {"generations": 6})
    whole = train(problem, settings, out=tmp_path / "whole")

    def stop_at_3(row):
        if row["generation"] == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(problem, settings, out=tmp_path / "cut", on_generation=stop_at_3)
    store = RunStore(tmp_path / "cut")
    assert store.read_json("run.json")["generations_done"] == 3
    resumed = train(problem, settings, out=tmp_path / "cut", resume=True)
    np.testing.assert_array_equal(whole.best, resumed.best)
    assert [r["fitness_max"] for r in whole.history] == [r["fitness_max"] for r in resumed.history]
    assert store.read_json("run.json")["status"] == "finished"


def test_run_store_holds_what_docs_promise(tmp_path):
    problem = reach_goal_problem()
    train(problem, TrainSettings(**SMALL | {"generations": 5}), out=tmp_path / "run")
    store = RunStore(tmp_path / "run")
    settings = store.read_json("settings.json")
    assert settings["strategy"]["population"] == 20 and settings["network"]["n_in"] == 3
    assert len(store.read_history()) == 5
    best = store.read_npz("best_networks.npz")
    assert "final" in best and "gen_00000" in best
    front = store.read_npz("front.npz")
    assert front["params"].shape[0] == front["fitness"].shape[0] >= 1
    assert store.file("curriculum.curric").read_text() == "# test\n"


def test_training_and_held_out_seeds_are_disjoint():
    s = TrainSettings(**SMALL | {"resample": True, "generations": 50})
    train_seeds = np.concatenate([training_seeds(s, g) for g in range(50)])
    assert not set(train_seeds) & set(held_out_seeds(3, 1000))
    fixed = TrainSettings(**SMALL)
    np.testing.assert_array_equal(training_seeds(fixed, 0), training_seeds(fixed, 7))


def test_random_networks_do_not_solve_it():
    """The known answer is not free: an untrained population's best is far below the learnt one."""
    from curricdsl.learn.loop import evaluate
    from curricdsl.learn.network import NetworkLayout
    from sim.starts import draw_episodes

    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL)
    pop = init_population(np.random.default_rng(0), NetworkLayout(3, 4), 20)
    batch = draw_episodes(problem.world, problem.assessment.sheep, problem.assessment.shepherd, [0, 1, 2], 200)
    fitness, _ = evaluate(problem, pop, batch, settings)
    assert np.median(fitness) < 10


def test_strategy_words_reach_the_learner():
    """`diversity` and `repair` in a curriculum's strategy set the PDE's guard and repair."""
    from types import SimpleNamespace

    from curricdsl.learn.curriculum import strategy_settings
    from curricdsl.learn.loop import pde_settings

    def settings(**strategy):
        return strategy_settings(SimpleNamespace(strategy=strategy, hidden_limit=None))

    assert (settings(diversity="dedupe").duplicate_removal, settings(diversity="dedupe").rate_restart) == (True, False)
    assert (settings(diversity="none").duplicate_removal, settings(diversity="none").rate_restart) == (False, False)
    assert settings(diversity="both").rate_restart and settings().rate_restart
    assert pde_settings(settings(repair="random")).rate_repair == "redraw"
    assert pde_settings(settings(repair="reflect", population=30, parents=5)).rate_repair == "reflect"
    assert settings(resample="fresh").resample and not settings(resample="fixed").resample


def test_survivors_are_not_rolled_out_again_and_change_nothing(monkeypatch):
    """With fixed starts a survivor's outcome is reused (Memo); the run is the same as rolling everything out."""
    import curricdsl.learn.loop as loop

    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL | {"generations": 6})
    rolled = []
    real = loop.rollout
    monkeypatch.setattr(loop, "rollout", lambda *a, **k: rolled.append(a[4].shape[0]) or real(*a, **k))
    with_memo = train(problem, settings)
    assert rolled[0] == 20 and all(n < 20 for n in rolled[1:])  # after the first generation, children only
    monkeypatch.setattr(loop, "Memo", lambda layout: None)
    rolled.clear()
    without = train(problem, settings)
    assert rolled == [20] * 6
    np.testing.assert_array_equal(with_memo.best, without.best)
    strip = lambda h: [{k: v for k, v in r.items() if k not in loop.TIMING_FIELDS} for r in h]  # noqa: E731
    assert strip(with_memo.history) == strip(without.history)


def test_a_child_that_differs_only_on_switched_off_units_is_its_parent_again(monkeypatch):
    """The Memo keys networks by the genes the policy reads (policy_key): such a child is not rolled out, and
    the fitness it is given is the one a rollout gives it."""
    import curricdsl.learn.loop as loop
    from curricdsl.learn.network import NetworkLayout

    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL)
    layout = NetworkLayout(n_in=problem.n_obs, hidden=settings.hidden)
    parent = init_population(np.random.default_rng(4), layout, 1)[0]
    parent[layout.switches] = [1.0, 0.0, 1.0, 0.2]
    child = parent.copy()
    child[layout.w_in.start + 1 * layout.n_in] += 3.0  # unit 1 is off
    child[layout.b_hidden.start + 3] -= 1.0  # and so is unit 3
    child[layout.crossover_rate] = 0.9
    other = parent.copy()
    other[layout.w_in.start] += 3.0  # unit 0 is on
    batch = problem.assessment.draw(problem.world, training_seeds(settings, 0))
    memo = loop.Memo(layout)
    fitness, outcome = loop.evaluate(problem, parent[None], batch, settings, memo)
    memo.keep(parent[None], outcome, parent[None])
    rolled = []
    real = loop.rollout
    monkeypatch.setattr(loop, "rollout", lambda *a, **k: rolled.append(a[4].shape[0]) or real(*a, **k))
    again, _ = loop.evaluate(problem, np.stack([child, other]), batch, settings, memo)
    assert rolled == [1]  # only `other`
    alone, _ = loop.evaluate(problem, child[None], batch, settings, None)
    assert again[0] == alone[0] == fitness[0]
    assert again[1] != fitness[0]


_KILLED = """
import sys, time
sys.path.insert(0, {tests!r})
from problems import reach_goal_problem
from curricdsl.learn.loop import train
from curricdsl.learn.problem import TrainSettings
train(reach_goal_problem(), TrainSettings(**{settings!r}), out={out!r}, on_generation=lambda row: time.sleep(0.05))
"""


def test_a_killed_run_resumes_bit_for_bit_from_its_last_checkpoint(tmp_path):
    """kill -9 between checkpoints: the history written after the last one is dropped, and the resumed run is
    the uninterrupted one."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    from curricdsl.learn.loop import CHECKPOINT_EVERY, TIMING_FIELDS

    problem = reach_goal_problem()
    settings = SMALL | {"generations": 3 * CHECKPOINT_EVERY}
    whole = train(problem, TrainSettings(**settings), out=tmp_path / "whole")
    out = tmp_path / "killed"
    script = _KILLED.format(tests=str(Path(__file__).parent), settings=settings, out=str(out))
    child = subprocess.Popen([sys.executable, "-c", script])
    store = RunStore(out)
    try:
        deadline = time.time() + 120
        while time.time() < deadline:  # kill it between its first and second checkpoint
            if store.file("checkpoint.npz").exists() and len(store.read_history()) > CHECKPOINT_EVERY + 2:
                break
            time.sleep(0.01)
        os.kill(child.pid, signal.SIGKILL)
    finally:
        child.wait()
    done = store.read_json("run.json")["generations_done"]
    assert done in (CHECKPOINT_EVERY, 2 * CHECKPOINT_EVERY)  # (the second only on a very slow machine)
    assert len(store.read_history()) >= done  # rows written after the checkpoint are dropped by the resume
    resumed = train(problem, TrainSettings(**settings), out=out, resume=True)
    np.testing.assert_array_equal(whole.best, resumed.best)
    strip = lambda h: [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in h]  # noqa: E731
    assert strip(store.read_history()) == strip(RunStore(tmp_path / "whole").read_history())
    for name in ("best_networks.npz", "front.npz"):
        a, b = store.read_npz(name), RunStore(tmp_path / "whole").read_npz(name)
        assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_a_torn_last_history_line_is_skipped(tmp_path):
    store = RunStore(tmp_path)
    store.write_history([{"generation": 0}, {"generation": 1}])
    with open(store.file("history.jsonl"), "a") as f:
        f.write('{"generation": 2, "fitn')
    assert [r["generation"] for r in store.read_history()] == [0, 1]


def test_a_stage_goes_on_from_the_population_it_is_given_and_ends_on_its_criterion(tmp_path):
    problem = reach_goal_problem()
    first = train(problem, TrainSettings(**SMALL | {"generations": 4}), out=tmp_path / "first")
    population = RunStore(tmp_path / "first").read_npz("population.npz")["params"]
    assert population.shape == (20, first.best.size)
    # from the first stage's networks the second starts where the first ended, not from random ones
    later = train(problem, TrainSettings(**SMALL | {"generations": 1, "seed": 9}), start=population)
    fresh = train(problem, TrainSettings(**SMALL | {"generations": 1, "seed": 9}))
    assert later.history[0]["fitness_max"] >= first.history[-1]["fitness_max"] > fresh.history[0]["fitness_max"]
    # the completion criterion ends a stage early, and a resume of it does not go on
    settings = TrainSettings(**SMALL | {"generations": 50, "until": 0.5})
    early = train(problem, settings, out=tmp_path / "early", start=population)
    assert len(early.history) < 50 and early.history[-1]["best_train_pass_rate"] >= 0.5
    assert all(r["best_train_pass_rate"] < 0.5 for r in early.history[:-1])
    again = train(problem, settings, out=tmp_path / "early", resume=True)
    assert len(again.history) == len(early.history)
    with pytest.raises(Exception, match="the stage before left"):
        train(problem, TrainSettings(**SMALL | {"population": 30, "generations": 1}), start=population)
