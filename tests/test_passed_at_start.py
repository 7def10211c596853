"""An assessment whose pass criterion holds where every episode starts is refused before any training
(evaluate/passed_at_start.py): a flock started in the goal trained nothing, exit 0, and the report said the row
passed in 100% of its runs. Some starts passing is warned of."""

from __future__ import annotations

import pytest

from conftest import tutorial_variant
from curricdsl.cli import main

START = "    start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)\n"
IN_GOAL = "    start sheep clustered in disc(0, 0, 3); shepherd at (5, 5)\n"
TINY = ["--generations", "1", "--runs", "1", "--population", "8", "--episodes", "1"]


def _variant(tmp_path, new: str, old: str = START):
    return tutorial_variant(tmp_path, old, new, "start.curric")


@pytest.mark.parametrize("command", [["train", "--skill", "driving"], ["evaluate", "--preset", "smoke"]])
def test_an_assessment_passed_at_every_start_is_refused_before_training(tmp_path, capsys, command):
    path = _variant(tmp_path, IN_GOAL)
    out = tmp_path / "out"
    assert main([command[0], str(path), *command[1:], "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"{path}:23:15: assessment `drive_env` is passed before its first step" in err, err
    assert "all 8 of the first training episodes" in err and "hint: start the flock" in err
    assert not (out / "tutorial").exists() and not (out / "summary.json").exists()


def test_a_layout_in_the_goal_among_others_still_trains(tmp_path, capsys):
    """Only an assessment none of whose starts needs a step is refused: one layout near the goal is a choice."""
    path = _variant(tmp_path, START + IN_GOAL)
    assert main(["train", str(path), "--skill", "driving", *TINY, "--out", str(tmp_path / "out")]) == 0
    assert "run 1/1 (seed 0)" in capsys.readouterr().out


PASS = "    pass when dist(gcm, goal) <= goal_radius\n"


def test_an_assessment_passed_at_some_starts_is_counted(tmp_path, capsys):
    # the shepherd starts at (115, 115), about 21.2 from the flock's centre, which a start passes half the time
    path = _variant(tmp_path, "    pass when dist(shepherd, gcm) > 21.21\n", PASS)
    main(["train", str(path), "--skill", "driving", "--out", str(tmp_path / "out"), *TINY[:4]])
    err = capsys.readouterr().err
    warned = [line for line in err.splitlines() if "warning: `drive_env` is passed at the start of" in line]
    assert len(warned) == 1 and f"{path}:23:15: warning:" in warned[0] and "so it teaches nothing" in warned[0]
    assert " of its first 8 training episodes" in warned[0] and "hint: start the flock" in err


def test_an_assessment_not_passed_at_its_starts_is_not_warned_of(tmp_path, capsys):
    path = _variant(tmp_path, PASS, PASS)
    main(["train", str(path), "--skill", "driving", "--out", str(tmp_path / "out"), *TINY[:4]])
    assert "is passed at the start" not in capsys.readouterr().err
