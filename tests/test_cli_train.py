"""`curricc train` as a user runs it: one line per generation, Ctrl-C checkpoints, --resume finishes the same."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ROOT, converted_interrupt

TUTORIAL = str(ROOT / "curricula" / "tutorial.curric")
ARGS = ["--skill", "driving", "--runs", "1", "--generations", "12", "--population", "12", "--episodes", "2"]


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


def _curricc(*args):
    return [sys.executable, "-m", "curricdsl", *args]


def _best(run_dir):
    with np.load(run_dir / "best_networks.npz") as data:
        return data["final"]


def test_interrupt_then_resume_equals_an_uninterrupted_run(tmp_path, cli):
    whole = cli("train", TUTORIAL, *ARGS, "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr
    assert whole.stdout.count(" gen ") == 12  # one line per generation off a terminal
    run = tmp_path / "cut" / "tutorial" / "driving-drive" / "seed-0"
    proc = subprocess.Popen(_curricc("train", TUTORIAL, *ARGS, "--out", str(tmp_path / "cut")),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        history = run / "history.jsonl"
        if history.exists() and len(history.read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == 0:  # it finished before the signal landed: nothing to resume, still a valid run
        return
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "--resume" in err
    done = json.loads((run / "run.json").read_text())["generations_done"]
    assert 1 <= done <= 12  # the signal may land while generation 3's files are written, or in the held-out episodes
    again = cli("train", TUTORIAL, *ARGS, "--out", str(tmp_path / "cut"))
    assert again.returncode == 2 and "--resume" in again.stderr  # an unfinished run is not silently restarted
    resumed = cli("train", TUTORIAL, *ARGS, "--out", str(tmp_path / "cut"), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    np.testing.assert_array_equal(_best(run), _best(tmp_path / "whole" / "tutorial" / "driving-drive" / "seed-0"))
    finished = cli("train", TUTORIAL, *ARGS, "--out", str(tmp_path / "cut"), "--resume")
    assert "already finished" in finished.stdout


def test_train_errors_are_one_line(cli, tmp_path):
    missing = cli("train", str(tmp_path / "nope.curric"), "--skill", "driving")
    assert missing.returncode == 2 and "no such file" in missing.stderr
    wrong = cli("train", TUTORIAL, "--skill", "flying", "--out", str(tmp_path))
    assert wrong.returncode == 2 and "flying" in wrong.stderr and "driving" in wrong.stderr
    bad = cli("train", TUTORIAL, "--skill", "driving", "--population", "2", "--out", str(tmp_path))
    assert bad.returncode == 2 and "population" in bad.stderr
    for res in (missing, wrong, bad):
        assert "Traceback" not in res.stderr


def test_settings_on_the_formative_line_override_the_strategy(cli, tmp_path):
    text = (ROOT / "curricula" / "tutorial.curric").read_text()
    edited = tmp_path / "lined.curric"
    edited.write_text(text.replace("    train driving with drive on drive_env",
                                   "    train driving with drive on drive_env generations 2 population 10"))
    res = cli("train", str(edited), "--skill", "driving", "--runs", "1", "--out", str(tmp_path / "runs"))
    assert res.returncode == 0, res.stderr
    assert "gen 2/2" in res.stdout and "gen 3/" not in res.stdout
    settings = json.loads((tmp_path / "runs" / "tutorial" / "driving-drive" / "seed-0" / "settings.json").read_text())
    assert settings["strategy"]["population"] == 10
    flagged = cli("train", str(edited), "--skill", "driving", "--runs", "1", "--generations", "3",
                  "--out", str(tmp_path / "flagged"))
    assert "gen 3/3" in flagged.stdout  # and a flag overrides the line


def test_a_finished_run_of_an_edited_curriculum_is_not_reused(cli, tmp_path):
    edited = tmp_path / "tutorial.curric"
    edited.write_text((ROOT / "curricula" / "tutorial.curric").read_text())
    args = ["train", str(edited), "--skill", "driving", "--runs", "1", "--generations", "2", "--population", "8",
            "--out", str(tmp_path / "runs")]
    assert cli(*args).returncode == 0
    edited.write_text(edited.read_text().replace("const bonus = 10", "const bonus = 50"))
    res = cli(*args)
    assert res.returncode == 2 and "curriculum text" in res.stderr
    edited.write_text(edited.read_text().replace("const bonus = 50", "const bonus = 10"))
    more = cli(*args[:-4], "--generations", "3", "--population", "8", "--out", str(tmp_path / "runs"))
    assert more.returncode == 2 and "generations (2 -> 3)" in more.stderr


def test_bench_train_times_a_row_of_the_shipped_curriculum(cli):
    """The benchmark runs each row in a worker of this checkout's own code: a renamed helper breaks it. Against
    this checkout itself, each side computes the same run, and the bench says so."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    if not (root / ".venv" / "bin" / "python").exists():
        pytest.skip("--against needs the checkout's .venv")
    done = cli("bench", "train", "--json", "--generations", "1", "--rows", "collect", "--against", str(root))
    assert done.returncode == 0, done.stderr
    figures = json.loads(done.stdout)
    row = figures["sides"]["this checkout"]["rows"][0]
    assert row["row"] == "collect" and row["seconds_per_generation"] > 0
    assert figures["same_results"] == {"collect": True}
    assert figures["sides"]["--against"]["rows"][0]["results"] == row["results"]


def test_bench_rollout_times_a_trained_row_against_a_checkout(cli, tmp_path):
    """The rollout benchmark rolls out docs/results' trained population in a worker of each checkout's own code:
    against this checkout itself both sides compute the same fitness, and the bench says so; a directory that
    holds no evaluation is a usage error, not a traceback."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    if not (root / ".venv" / "bin" / "python").exists():
        pytest.skip("--against needs the checkout's .venv")
    done = cli("bench", "rollout", "--json", "--rows", "collect", "--rounds", "1", "--repeat", "1",
               "--against", str(root))
    assert done.returncode == 0, done.stderr
    row = json.loads(done.stdout)["rows"][0]
    assert row["row"] == "collect" and row["steps"] > 0 and row["same_fitness"]
    assert row["ratio"] > 0 and row["sides"]["--against"]["ns_per_step"] > 0
    missing = cli("bench", "rollout", "--results", str(tmp_path))
    assert missing.returncode == 2 and "no evaluation at" in missing.stderr and "Traceback" not in missing.stderr


def test_a_ctrl_c_that_numba_turns_into_another_error_is_still_an_interrupt(tmp_path, monkeypatch, capsys):
    """numba's dispatch once turned a KeyboardInterrupt raised inside it into a TypeError (CI, in a rollout of
    the interrupted run): a SIGINT that lands in there still ends the run as an interrupt, with --resume."""
    import curricdsl.learn.loop as loop
    from curricdsl.cli import main

    monkeypatch.setattr(loop, "held_out", converted_interrupt())
    previous = signal.getsignal(signal.SIGINT)
    status = main(["train", TUTORIAL, "--skill", "driving", "--runs", "1", "--generations", "2",
                   "--population", "8", "--out", str(tmp_path / "runs")])
    assert signal.getsignal(signal.SIGINT) is previous  # the command put its own handler back
    err = capsys.readouterr().err
    assert status == 130, err
    assert "interrupted" in err and "--resume" in err and "internal error" not in err


def test_the_hint_for_an_instruction_not_trained_names_each_instruction_once():
    from types import SimpleNamespace

    from curricdsl.errors import UsageError
    from curricdsl.learn.curriculum import formative_line

    lines = [("s.driving", "drive", "near"), ("s.driving", "drive", "far"), ("s.driving", "drive2", "near")]
    with pytest.raises(UsageError) as refused:
        formative_line(SimpleNamespace(formative=lines), "driving", "collect")
    assert refused.value.hint == "instructions for 'driving': drive, drive2"
