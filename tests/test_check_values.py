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
    (d,) = errors(TUTORIAL.replace("train driving with drive on drive_env", "train driving with drive on drive_env hidden 0"))
    assert d.code == "E060"
    (d,) = errors(TUTORIAL.replace("train driving with drive on drive_env", "train driving with drive on drive_env runs 0"))
    assert d.code == "E084" and "strategy section" in d.hints[0]  # a line's runs are refused, not ranged


# ---------------------------------------------------------------- one schema: check refuses what training refuses

from hypothesis import given, settings, strategies as st  # noqa: E402

from curricdsl.schema import AssessmentSettings, Strategy, TrainSettings  # noqa: E402

NUMBERS = st.sampled_from([-1, 0, 1, 2, 3, 4, 5, 8, 20, 999, 1000, 1001, 100_000, 100_001, 1_000_001,
                           2**31 - 1, 2**31, 3_000_000_000, 2.5])


@settings(max_examples=120, deadline=None, derandomize=True)
@given(population=NUMBERS, parents=NUMBERS, generations=NUMBERS, runs=NUMBERS, seed=NUMBERS, hidden=NUMBERS,
       episodes=NUMBERS)
def test_the_strategy_check_accepts_is_the_one_training_takes(population, parents, generations, runs, seed,
                                                               hidden, episodes):
    """No limit of its own: the checker accepts a strategy exactly when curricdsl.schema.Strategy (derived
    from TrainSettings) does, and then training's own record builds from it."""
    given_ = dict(population=population, parents=parents, generations=generations, runs=runs, seed=seed,
                  hidden=hidden, episodes=episodes)
    line = " ".join(f"{k} {v}" for k, v in given_.items())
    text = TUTORIAL.replace(LEARNER, f"learner spann_r {line}").replace("hidden 10 episodes 4", "episodes 4").replace(
        "network hidden <= 10", "network hidden <= 1000")
    refused = any(d.code in ("E060", "E061") for d in errors(text))
    try:
        Strategy(**given_).train_settings()
        valid = True
    except ValueError:
        valid = False
    assert refused != valid, (given_, [d.message for d in errors(text)])


def test_the_defaults_are_one_value_each():
    from curricdsl.compiler import api
    from curricdsl.learn.problem import Assessment

    assert api.DEFAULT_PASS_RATE == AssessmentSettings().pass_rate == Assessment("a", None, None, 1).pass_rate == 0.5
    assert api.DEFAULT_EPISODES == AssessmentSettings().episodes == Assessment("a", None, None, 1).episodes
    strategy = Strategy()
    assert {k: api.STRATEGY_DEFAULTS[k] for k in strategy.model_dump()} == strategy.model_dump()
    assert strategy.train_settings() == TrainSettings()  # the section's defaults are the learner's


def test_act_ranges_are_the_learners_or_refused():
    """Honoured or refused: the learner's outputs are not rescaled, so another range is an error at its place
    (before this, `heading in [0, 1]` trained exactly as [0, 2 pi])."""
    from curricdsl.compiler import api
    from curricdsl.schema import ACTIONS
    from curricdsl.syntax import parse

    assert errors(TUTORIAL) == []
    for act, bad in [("act heading in [0, 1], speed in [0, 1]", ["heading"]),
                     ("act heading in [0, 2 * pi], speed in [0, 0.5]", ["speed"]),
                     ("act heading in [-pi, pi], speed in [0.5, 1]", ["heading", "speed"])]:
        text = TUTORIAL.replace("act heading in [0, 2 * pi], speed in [0, 1]", act)
        found = [d for d in errors(text) if d.code == "E045"]
        line = text.split("\n").index(f"    {act}") + 1
        assert [d.message.split("`")[1] for d in found] == bad and {d.span.line for d in found} == {line}
    ctx = __import__("curricdsl.check", fromlist=["analyse"]).analyse(parse(TUTORIAL))
    assert api.actions(ctx) == {name: (lo, hi) for name, (lo, hi, _, _) in ACTIONS.items()}


def test_the_ir_does_not_import_the_interpreter():
    """The circle ir <-> interpret (through folding) is cut: folding uses the prelude."""
    import subprocess
    import sys

    code = "import sys, curricdsl.compiler.ir; sys.exit('curricdsl.compiler.interpret' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# ---------------------------------------------------------------- world parameters in the project's words


def _world(params: str, start: str = "disc(100, 100, 5)") -> list:
    return errors(TUTORIAL.replace("N = 10, n = 9", params).replace("disc(100, 100, 5)", start))


@pytest.mark.parametrize("params, code, words", [
    ("N = 10, n = 9, expert_slowdown = 2", "E060", "is a switch: 1 (on) or 0 (off), not 2"),
    ("N = 10, n = 9, expert_slowdown = 0.5", "E060", "is a switch: 1 (on) or 0 (off), not 0.5"),
    ("N = 10, n = 9, expert_slowdown = -1", "E060", "is a switch"),
    ("N = 10, n = 9, expert_slowdown = True", "E020", "unknown name `True`"),
    ("N = 10, n = 1e30", "E060", "`n` = 1e+30 is out of range: it must be from 0 to N - 1 = 9"),
    ("N = 10, n = -1", "E060", "it must be from 0 to N - 1 = 9"),
    ("N = 10.5, n = 9", "E061", "`N` must be a whole number, not 10.5"),
    ("N = 0, n = 0", "E060", "`N` = 0 is out of range: it must be from 1 to 1000"),
    ("N = 10, n = 9, p = 2", "E060", "`p` = 2 is out of range: it must be from 0 to 1"),
    ("N = 10, n = 9, L = 0", "E060", "`L` = 0 is out of range: it must be above 0"),
])
def test_every_kind_of_world_parameter_is_told_in_the_projects_words(params, code, words):
    (d,) = _world(params)
    assert d.code == code and words in d.message, d.message
    text = d.message + " ".join(d.hints)
    assert "Input should" not in text and "valid boolean" not in text and "it must be Input" not in text
    assert d.hints, "every world-parameter error has a hint"


def test_a_switch_hint_says_how_to_write_it():
    for value, word in (("2", "1"), ("True", "1"), ("false", "0"), ("on", "1")):
        (d,) = _world(f"N = 10, n = 9, expert_slowdown = {value}")
        assert "1 (on) or 0 (off)" in d.message + " ".join(d.hints), (value, d)
        if d.code == "E020":
            assert d.hints[0].endswith(f"write {word}")


def test_a_vector_world_parameter_is_one_error_not_two():
    assert [d.code for d in _world("N = 10, n = 9, goal_x = (1, 2)")] == ["E033"]


def test_a_parameter_without_a_value_is_not_followed_by_a_check_against_a_default():
    """n = N - 1 has no value (E038); n < N is not then checked against n's default 20."""
    assert [d.code for d in _world("N = 5 * 2, n = N - 1")] == ["E038"]
    found = _world("N = 5 * 2, n = N - 1, p = 2")  # the other parameters are still checked, each alone
    assert [d.code for d in found] == ["E038", "E060"] and "`p` = 2" in found[1].message


def test_a_default_in_the_rule_across_fields_is_named():
    (d,) = _world("N = 10")
    assert "n (nearest neighbours) must be < N" in d.message and "`n` is not given: it is its default, 20" in d.hints[0]


# ---------------------------------------------------------------- magnitudes the world cannot move at


@pytest.mark.parametrize("params, start, words", [
    ("N = 10, n = 9, e = 1e300", "disc(100, 100, 5)", "world parameter `e` = 1e+300 is too large"),
    ("N = 10, n = 9, rho_a = 1e200", "disc(100, 100, 5)", "world parameter `rho_a` = 1e+200 is too large"),
    ("N = 10, n = 9", "disc(1e300, 100, 6)", "the sheep's start in assessment `drive_env` reaches 1e+300"),
    ("N = 10, n = 9", "disc(1e20, 100, 6)", "reaches 1e+20 from the origin"),
    ("N = 10, n = 9, goal_x = 1e300", "disc(100, 100, 5)", "the goal's `goal_x` reaches 1e+300"),
    ("N = 10, n = 9, L = 1e200", "disc(100, 100, 5)", "the field side `L` reaches"),
    ("N = 10, n = 9, delta = 1e300", "disc(100, 100, 5)", "world parameter `delta` = 1e+300 is too large"),
    ("N = 10, n = 9, delta_s = 1e-20", "disc(100, 100, 5)", "world parameter `delta_s` = 1e-20 is too small"),
    ("N = 10, n = 9, delta_s = 0", "disc(100, 100, 5)", "world parameter `delta_s` = 0 is out of range: the shepherd "
                                                         "never moves"),
    ("N = 10, n = 9, delta = 0, delta_s = 0", "disc(100, 100, 5)", "the shepherd never moves"),
])
def test_a_world_too_large_or_too_fine_to_move_is_refused_at_its_place(params, start, words):
    found = _world(params, start)
    assert found and {d.code for d in found} == {"E060"}, found
    assert any(words in d.message for d in found), [d.message for d in found]
    assert all(d.hints for d in found)


def test_the_magnitudes_a_world_still_moves_at_are_accepted():
    for params, start in [("N = 10, n = 9, e = 1e100", "disc(100, 100, 5)"), ("N = 10, n = 9", "disc(1e11, 100, 6)"),
                          ("N = 10, n = 9, delta = 1e-9, delta_s = 1e-9", "disc(100, 100, 5)"),
                          ("N = 10, n = 9, delta = 0", "disc(100, 100, 5)")]:
        assert _world(params, start) == [], params


def test_e_1e300_really_freezes_the_world():
    """Why the limit: with e = 1e300 the heading's length squared is inf and a sheep's unit step is 0."""
    import math

    fx = 0.5 + 1.05 + 2 + 1 + 1e300 * 0.6
    d = math.sqrt(fx * fx + fx * fx)
    assert d == math.inf and fx / d == 0.0
