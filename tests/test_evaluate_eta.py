"""The training time left that an evaluation's progress lines show: its work per job, and the pace so far."""

from __future__ import annotations

from pathlib import Path

from conftest import ROOT
from curricdsl.evaluate import plan
from curricdsl.evaluate.eta import Remaining, job_units
from curricdsl.evaluate.presets import PRESETS
from curricdsl.evaluate.runs import compiled_for


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_the_time_left_is_the_pace_so_far_times_the_work_left():
    clock = Clock()
    left = Remaining({"a": 1.0, "b": 1.0, "c": 2.0, "d": 4.0}, clock)
    assert left.text() == ""  # no pace before a run is trained
    clock.now = 300.0
    left.finished({"job": "a", "status": "finished"})  # 1 unit in 5 min: 7 left
    assert left.text() == "about 35 min of training left"
    left.finished({"job": "d", "status": "reused"})  # took no time: 3 left at the same pace
    assert left.text() == "about 15 min of training left"
    clock.now = 600.0
    left.finished({"job": "b", "status": "failed"})  # 2 units in 10 min: 2 left
    assert left.text() == "about 10 min of training left"
    clock.now = 601.0
    left.finished({"job": "c", "status": "finished"})
    assert left.text() == ""  # nothing left


def test_short_and_long_times_read_as_such():
    clock = Clock()
    left = Remaining({"a": 1.0, "b": 1.0, "c": 1000.0}, clock)
    clock.now = 10.0
    left.finished({"job": "a", "status": "finished"})
    assert left.text() == "about 2.8 h of training left"  # 1001 units at 10 s
    left = Remaining({"a": 1.0, "b": 2.0}, clock := Clock())
    clock.now = 10.0
    left.finished({"job": "a", "status": "finished"})
    assert left.text() == "under a minute of training left"


def test_a_jobs_work_is_its_generations_population_episodes_and_steps():
    path = ROOT / "curricula" / "shepherding.curric"
    compiled = compiled_for(str(path))
    p = PRESETS["quick"]
    _, train, summative = plan.jobs(compiled, path, Path("/tmp/unused"), [1], p.train_overrides(), p.held_out,
                                    True, True, ())
    units = {j.row.key: job_units(compiled, j) for j in train}
    # the strategy's population 50 and episodes 8 (16 for the collector's chain stage), 40 generations
    assert units["formative/collect"] == 40 * 50 * 8 * 500
    assert units["summative/concurrent"] == 40 * 50 * 8 * 1000
    assert units["formative/collect_anywhere"] == 40 * 50 * 16 * 500
    assert all(job_units(compiled, j) == 0 for j in summative)


def test_the_pool_starts_the_longest_runs_first():
    from dataclasses import dataclass

    from curricdsl.evaluate.executor import _longest_first

    @dataclass(frozen=True)
    class Job:
        name: str

    jobs = [Job("a"), Job("b"), Job("c"), Job("d")]
    left = Remaining({"a": 1.0, "b": 3.0, "c": 2.0, "d": 3.0})
    assert _longest_first(jobs, left) == [1, 3, 2, 0]  # ties (b, d) in job order
    assert _longest_first(jobs, None) == [0, 1, 2, 3]


def test_long_runs_get_a_process_per_core_and_short_ones_one():
    from curricdsl.evaluate.executor import LONG_RUN, default_workers, workers_for

    assert workers_for([]) == 1
    assert workers_for([LONG_RUN / 2] * 5 + [LONG_RUN * 10]) == 1  # the median run decides
    assert workers_for([LONG_RUN] * 3) == default_workers()
    path = ROOT / "curricula" / "shepherding.curric"
    compiled = compiled_for(str(path))
    for preset, want in (("smoke", 1), ("quick", 1), ("paper", default_workers())):
        p = PRESETS[preset]
        _, train, _ = plan.jobs(compiled, path, Path("/tmp/unused"), [1, 2], p.train_overrides(), p.held_out,
                                True, True, ())
        assert workers_for([job_units(compiled, j) for j in train]) == want, preset


def test_progress_lines_count_across_the_waves_of_an_evaluation():
    from curricdsl.evaluate.executor import _progress

    lines = []
    log = lambda text, **kw: lines.append(text)  # noqa: E731
    with _progress("training, wave 2", 2, None, counted=(5, 7)) as tick:
        for name in ("formative/drive_ho seed 1", "formative/drive_ho seed 2"):
            tick({"job": name, "status": "finished"}, log)
    assert [line.split("]")[0] for line in lines] == ["[6/7", "[7/7"]  # was [1/2], [2/2] under "7 training runs"
    with _progress("summative", 2) as tick:
        tick({"job": "summative seed 1", "status": "finished"}, log)
    assert lines[-1].startswith("[1/2] summative seed 1")
