"""An assessment whose pass criterion holds where every episode starts is refused before any training
(evaluate/passed_at_start.py): a flock started in the goal trained nothing, exit 0, and the report said the row
passed in 100% of its runs."""

from __future__ import annotations

import pytest

from conftest import ROOT
from curricdsl.cli import main

TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
START = "    start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)\n"
IN_GOAL = "    start sheep clustered in disc(0, 0, 3); shepherd at (5, 5)\n"
TINY = ["--generations", "1", "--runs", "1", "--population", "8", "--episodes", "1"]


def _variant(tmp_path, new: str):
    assert START in TUTORIAL
    path = tmp_path / "start.curric"
    path.write_text(TUTORIAL.replace(START, new, 1), encoding="utf-8")
    return path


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
