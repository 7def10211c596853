"""Values known before a run: in their ranges, with the range in the message."""

from __future__ import annotations

from pathlib import Path

import pytest

from curricdsl.check import check
from curricdsl.syntax import parse

TUTORIAL = (Path(__file__).resolve().parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
LEARNER = "learner spann_r population 20 generations 30 parents 6 runs 2"


def errors(text: str):
    return [d for d in check(parse(text)) if d.is_error]


@pytest.mark.parametrize("setting, value, limits", [
    ("population", "3", "from 4 to 100000"), ("generations", "0", "from 1 to 1000000"), ("runs", "1001", "from 1 to 1000"),
    ("parents", "2", "at least 3"), ("seed", "-1", "from 0 to 2147483648"), ("hidden", "0", "from 1 to 1000"),
])
def test_strategy_ranges_are_in_the_message(setting, value, limits):
    """The limits are TrainSettings' (curricdsl.schema), the ones training enforces."""
    text = TUTORIAL.replace(LEARNER, f"learner spann_r {setting} {value}").replace("hidden 10 episodes 4", "episodes 4")
    (d,) = errors(text)
    assert d.code == "E060" and limits in d.message and f"`{setting}` = {value}" in d.message


def test_parents_cannot_exceed_the_population():
    (d,) = errors(TUTORIAL.replace("parents 6", "parents 21"))
    assert d.code == "E060" and "population (20)" in d.message


def test_counts_must_be_whole_numbers_and_values_static():
    assert [d.code for d in errors(TUTORIAL.replace("runs 2", "runs 2.5"))] == ["E061"]
    assert [d.code for d in errors(TUTORIAL.replace("steps 400", "steps N * 40"))] == []
    assert [d.code for d in errors(TUTORIAL.replace("steps 400", "steps t"))] == ["E038"]


def test_world_parameters_are_validated_by_the_world():
    (d,) = errors(TUTORIAL.replace("N = 10, n = 9", "N = 0, n = 0"))
    assert d.code == "E060" and "`N`" in d.message and "from 1 to 1000" in d.message
    (d,) = errors(TUTORIAL.replace("N = 10, n = 9", "N = 10, n = 12"))
    assert "n (nearest neighbours) must be < N" in d.message


def test_consts_feed_static_values():
    text = TUTORIAL.replace("const bonus = 10", "const bonus = 10\nconst many = 2 * bonus").replace(
        "steps 400", "steps many * 1000000")
    (d,) = errors(text)
    assert d.code == "E060" and "20000000" in d.message


def test_pass_rate_and_ranges():
    assert [d.code for d in errors(TUTORIAL.replace("pass rate 0.5", "pass rate 0"))] == ["E060"]
    assert [d.code for d in errors(TUTORIAL.replace("speed in [0, 1]", "speed in [1, 0]"))] == ["E045"]
    assert [d.code for d in errors(TUTORIAL.replace("disc(100, 100, 5)", "disc(100, 100, -5)"))] == ["E060"]


def test_settings_words_and_unknown_keys():
    (d,) = errors(TUTORIAL.replace("episodes 4", "episodes 4 resample fixd"))
    assert d.code == "E056" and "did you mean `fixed`?" in d.hints
    (d,) = errors(TUTORIAL.replace("episodes 4", "episodes 4 populaton 5"))
    assert d.code == "E052" and "did you mean `population`?" in d.hints
    (d,) = errors(TUTORIAL.replace("train driving with drive on drive_env", "train driving with drive on drive_env runs 0"))
    assert d.code == "E060"
