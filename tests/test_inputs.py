"""The learner's inputs at the start of its episodes are checked finite before any training (evaluate/inputs.py):
a sense of inf or a frame of NaN trained to the end with exit 0, and reported a held-out pass rate."""

from __future__ import annotations

import pytest

from conftest import tutorial_variant
from curricdsl.cli import main

SENSE = "    sense (shepherd - gcm) / L, (gcm - goal) / L, bias\n"


def _variant(tmp_path, old: str, new: str):
    return tutorial_variant(tmp_path, old, new, "bad.curric")


@pytest.mark.parametrize("command", [["train", "--skill", "driving"], ["evaluate", "--preset", "smoke"]])
def test_an_input_that_is_not_finite_is_refused_before_training(tmp_path, capsys, command):
    path = _variant(tmp_path, SENSE, "    sense (shepherd - gcm) / L, 1 / dist(shepherd, shepherd), bias\n")
    out = tmp_path / "out"
    assert main([command[0], str(path), *command[1:], "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "the learner's inputs are not finite at the start of the episodes of `drive_env`" in err
    assert f"{path}:14:11: " in err and "input 3 of 4 is inf" in err and "entry's senses" in err
    assert not (out / "tutorial").exists() and not (out / "summary.json").exists()


def test_a_frame_that_is_not_finite_is_named_as_the_frame(tmp_path, capsys):
    path = _variant(tmp_path, SENSE, SENSE + "    frame log(dist(shepherd, shepherd))\n")
    assert main(["train", str(path), "--skill", "driving", "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "the frame's angle is -inf" in err and "entry's frame" in err


LATER = "    sense (shepherd - gcm) / L, (gcm - goal) / L, log(200 - t), bias\n"  # NaN from t = 201


def test_an_input_that_turns_nan_later_stops_training_naming_the_input(tmp_path, capsys):
    path = _variant(tmp_path, SENSE, LATER)
    assert main(["train", str(path), "--skill", "driving", "--out", str(tmp_path / "out"), "--generations", "1",
                 "--runs", "1"]) == 1
    err = capsys.readouterr().err
    assert "the network's action is NaN at step 202 of a training episode (instruction 'drive')" in err
    assert "input 5 of 6 is nan there" in err and "nonfinite worst" in err


def test_with_nonfinite_worst_such_a_network_scores_worst_and_training_goes_on(tmp_path, capsys):
    path = _variant(tmp_path, SENSE, LATER)
    path.write_text(path.read_text().replace("hidden 10 episodes 4", "hidden 10 episodes 4 nonfinite worst"))
    assert main(["train", str(path), "--skill", "driving", "--out", str(tmp_path / "out"), "--generations", "1",
                 "--runs", "1"]) == 0
    assert "fitness min -1e+300" in capsys.readouterr().out
