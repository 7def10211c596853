"""A Ctrl-C that numba's dispatch turns into another error: noted while a command runs, and only then."""

from __future__ import annotations

import signal

import numpy as np
import pytest

import curricdsl.learn.loop as loop
from conftest import converted_interrupt
from curricdsl.interrupts import interrupted, noting_interrupts
from curricdsl.learn.problem import TrainSettings
from curricdsl.learn.runstore import RunStore
from problems import reach_goal_problem

SMALL = dict(population=20, generations=6, parents=6, hidden=4, episodes=6, seed=3)


def test_a_note_lasts_only_while_its_block_runs():
    before = signal.getsignal(signal.SIGINT)
    with noting_interrupts():
        with pytest.raises(TypeError):
            converted_interrupt()()
        assert interrupted()
    assert not interrupted()  # a later error in this process is its own, not this Ctrl-C
    assert signal.getsignal(signal.SIGINT) is before


def test_off_the_main_thread_nothing_is_installed():
    """Python delivers signals to the main thread only, and signal.signal raises elsewhere."""
    import threading

    before, seen = signal.getsignal(signal.SIGINT), []

    def block():
        with noting_interrupts():
            seen.append(interrupted())

    worker = threading.Thread(target=block)
    worker.start()
    worker.join()
    assert seen == [False] and signal.getsignal(signal.SIGINT) is before


def test_a_converted_ctrl_c_in_a_generation_checkpoints_and_resumes_exactly(tmp_path, monkeypatch):
    """The SIGINT lands in generation 3's rollout and surfaces as a TypeError: the run still ends as an
    interrupt with the three finished generations checkpointed, and the resume is the uninterrupted run."""
    problem = reach_goal_problem()
    settings = TrainSettings(**SMALL)
    whole = loop.train(problem, settings, out=tmp_path / "whole")
    evaluate, calls = loop.evaluate, []
    stop = converted_interrupt()

    def third_is_cut(*args, **kwargs):
        calls.append(1)
        return stop() if len(calls) == 4 else evaluate(*args, **kwargs)

    monkeypatch.setattr(loop, "evaluate", third_is_cut)
    with noting_interrupts(), pytest.raises(KeyboardInterrupt):
        loop.train(problem, settings, out=tmp_path / "cut")
    monkeypatch.setattr(loop, "evaluate", evaluate)
    store = RunStore(tmp_path / "cut")
    assert store.read_json("run.json")["generations_done"] == 3
    resumed = loop.train(problem, settings, out=tmp_path / "cut", resume=True)
    np.testing.assert_array_equal(whole.best, resumed.best)
    assert [r["fitness_max"] for r in whole.history] == [r["fitness_max"] for r in resumed.history]


def test_outside_a_command_the_converted_error_is_the_runs_error(tmp_path, monkeypatch):
    """With no command noting (a library call, or after an earlier command in the same process put its own
    handler back), an error is not taken for an interrupt."""
    from curricdsl.interrupts import note_interrupts

    before = signal.getsignal(signal.SIGINT)
    note_interrupts()  # as a pool worker does, for good
    try:
        with pytest.raises(TypeError):
            converted_interrupt()()
        assert interrupted()
    finally:
        signal.signal(signal.SIGINT, before)
    assert not interrupted()
    monkeypatch.setattr(loop, "evaluate", lambda *a, **k: (_ for _ in ()).throw(TypeError("broken")))
    with pytest.raises(TypeError, match="broken"):
        loop.train(reach_goal_problem(), TrainSettings(**SMALL), out=tmp_path / "run")


def test_a_process_spawned_in_the_window_starts_with_ctrl_c_ignored():
    """Pool workers are spawned with SIGINT ignored, so that one that is hit while it starts prints no traceback;
    the handler of this process is back after the window."""
    import subprocess
    import sys

    from curricdsl.interrupts import spawned_ignoring_interrupts

    probe = [sys.executable, "-c", "import signal; print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN)"]
    before = signal.getsignal(signal.SIGINT)
    with spawned_ignoring_interrupts():
        inside = subprocess.run(probe, capture_output=True, text=True).stdout.strip()
    assert signal.getsignal(signal.SIGINT) is before
    outside = subprocess.run(probe, capture_output=True, text=True).stdout.strip()
    assert (inside, outside) == ("True", "False")


def test_a_pool_worker_notes_ctrl_c_only_while_it_runs_a_job(monkeypatch):
    """Idle, a worker ignores SIGINT (its parent stops the pool); during a job it notes it, so that the run
    checkpoints and an interrupt that numba converts is still an interrupt."""
    import curricdsl.evaluate.runs as runs
    from curricdsl.evaluate.threads import start_worker, worker_job
    from curricdsl.interrupts import _note

    import numba

    before, threads, seen = signal.getsignal(signal.SIGINT), numba.get_num_threads(), []
    monkeypatch.setattr(runs, "run_job", lambda job: seen.append(signal.getsignal(signal.SIGINT) is _note) or job)
    try:
        start_worker(1)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert worker_job("job") == "job" and seen == [True]
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)
        numba.set_num_threads(threads)
