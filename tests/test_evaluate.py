"""Formative and summative evaluation: every row planned and filled, resumable, broken runs reported."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT, converted_interrupt
from curricdsl.evaluate.summary import wilson


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


def test_every_row_of_the_shipped_curriculum_is_evaluated(smoke_evaluation):
    out, summary = smoke_evaluation
    rows = {r["key"]: r for r in summary["rows"]}
    summative = {f"summative/{v}{at}" for v in ("hierarchy", "concurrent", "baseline", "expert")
                 for at in ("", "@shepherd_far_env", "@shepherd_side_env")}
    assert set(rows) == {"formative/collect", "formative/drive", "formative/collect_literal",
                         "formative/drive_quiet", "formative/collect_anywhere", "formative/drive_around",
                         "formative/drive_handover"} | summative
    # the chains: each stage names the row it starts from, the hand-over line the hierarchy's collector too
    assert rows["formative/drive_around"]["after"] == "formative/drive"
    assert rows["formative/drive_handover"]["needs"] == ["formative/drive_around", "formative/collect_anywhere"]
    for row in rows.values():
        assert row["evaluated_runs"] == row["runs"] == 1, row
        assert 0.0 <= row["ci95"][0] <= row["ci95"][1] <= 1.0
    assert rows["formative/collect_literal"]["revises"] == "collect"
    assert rows["summative/expert"]["fitness"] is None and rows["formative/drive"]["fitness"] is not None
    # Strömbom's expert herds N = 20, n = 12 (n > 0.53 N) in the summative environment
    assert rows["summative/expert"]["pass_rates"][0]["seed"] == 1
    assert rows["summative/expert"]["pass_rates"][0]["pass_rate"] >= 2 / 3
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["rows"] == summary["rows"]
    run = out / "formative" / "drive" / "seed-1"
    for name in ("run.json", "history.jsonl", "episodes.npz", "generations.npz", "attribution.npz"):
        assert (run / name).exists(), name
    assert (out / "summative" / "seed-1.json").exists()


def test_a_second_evaluation_redoes_nothing(smoke_evaluation):
    from curricdsl.evaluate.evaluation import evaluate

    out, first = smoke_evaluation
    again = evaluate(ROOT / "curricula" / "shepherding.curric", out, preset="smoke", log=lambda *a, **k: None)
    assert {o["status"] for o in again["outcomes"]} == {"skipped"}
    assert again["rows"] == first["rows"]


def test_an_edited_curriculum_does_not_mix_with_old_results(smoke_evaluation, tmp_path):
    from curricdsl.errors import UsageError
    from curricdsl.evaluate.evaluation import evaluate

    out, _ = smoke_evaluation
    edited = tmp_path / "shepherding.curric"
    edited.write_text((ROOT / "curricula" / "shepherding.curric").read_text() + "\n# edited\n")
    with pytest.raises(UsageError, match="different version"):
        evaluate(edited, out, preset="smoke", log=lambda *a, **k: None)


def test_a_broken_run_is_reported_and_the_others_go_on(cli, tmp_path):
    out = tmp_path / "broken"
    res = cli("evaluate", str(ROOT / "tests" / "data" / "broken.curric"), "--preset", "smoke", "--out", str(out))
    assert res.returncode == 1, res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    summary = json.loads((out / "summary.json").read_text())
    rows = {r["key"]: r for r in summary["rows"]}
    assert rows["formative/drive"]["evaluated_runs"] == 1
    failed = rows["formative/drive_nan"]["failed"]
    assert failed and "broken" in failed[0]["error"] and "non-finite" in failed[0]["error"]
    assert "drive_nan" in res.stdout and "failed" in res.stdout


def test_a_ctrl_c_that_numba_turns_into_another_error_stops_the_evaluation(tmp_path, monkeypatch, capsys):
    """An evaluation on one worker trains in its own process: a SIGINT that numba's dispatch turns into another
    error (a TypeError, seen once in CI) stops the evaluation as an interrupt, and the run is not recorded as
    failed, nor does the next job start."""
    import signal

    import curricdsl.evaluate.runs as runs
    from curricdsl.cli import main

    calls = []
    monkeypatch.setattr(runs, "train", converted_interrupt(calls))
    out = tmp_path / "tutorial"
    previous = signal.getsignal(signal.SIGINT)
    status = main(["evaluate", str(ROOT / "curricula" / "tutorial.curric"), "--preset", "smoke", "--workers",
                   "1", "--formative", "--out", str(out)])
    assert signal.getsignal(signal.SIGINT) is previous  # the command put its own handler back
    err = capsys.readouterr().err
    assert status == 130, err
    assert "interrupted" in err and "internal error" not in err
    assert calls == [1]
    assert not list(out.rglob("failed.json"))


def test_wilson_interval_known_values():
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_wilson_interval_holds_the_rate_exactly():
    """10 of 10 once gave an upper end of 0.9999999999999999, below the rate, and the report's error bar failed."""
    for n in range(1, 60):
        for k in range(n + 1):
            lo, hi = wilson(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n, lo, hi)
    assert wilson(10, 10)[1] == 1.0


def test_a_ctrl_c_of_an_evaluation_on_two_workers_ends_as_an_interrupt(tmp_path):
    """A Ctrl-C that reaches the command while its two workers train (SIGINT to it alone, as `timeout -s INT`
    sends it): exit 130 and the resume line, not an internal error from stopping the pool."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "tutorial"
    proc = subprocess.Popen([sys.executable, "-m", "curricdsl", "evaluate", str(ROOT / "curricula" / "tutorial.curric"),
                             "--preset", "quick", "--runs", "2", "--workers", "2", "--formative", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if any(len(h.read_text().splitlines()) >= 2 for h in out.rglob("history.jsonl")):
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the evaluation ended before a run had trained two generations"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "internal error" not in err and "Traceback" not in err
    assert "run the same command again to resume" in err
