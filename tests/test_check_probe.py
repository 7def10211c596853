"""Defects a probe of the language found: each is refused by check itself, with a code and a span, never a
traceback; and the messages say what the language allows."""

from __future__ import annotations

from pathlib import Path

import pytest

from curricdsl.check import check
from curricdsl.syntax import parse

TUTORIAL = (Path(__file__).resolve().parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")


def variant(*edits: tuple[str, str]) -> str:
    text = TUTORIAL
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def errors(*edits: tuple[str, str]):
    return [d for d in check(parse(variant(*edits))) if d.is_error]


# ------------------------------------------------------------ folding values of the wrong type

NESTED = "norm(((1, 2), 3))"


@pytest.mark.parametrize("edit", [
    ("award approach", f"award {NESTED}"),
    ("const bonus = 10", f"const bonus = {NESTED}"),
    ("sense (shepherd - gcm) / L", f"sense {NESTED}"),
    ("pass when dist(gcm, goal) <= goal_radius", f"pass when {NESTED} > 1"),
    ("steps 400", f"steps {NESTED}"),
    ("N = 10, n = 9", f"N = 10, n = 9, L = {NESTED}"),
    ("disc(100, 100, 5)", f"disc(100, 100, {NESTED})"),
    ("hidden 10 episodes 4", f"hidden 10 episodes {NESTED}"),
    ("network hidden <= 10", f"network hidden <= {NESTED}"),
    ("award approach", f"award norm(prev(((1, 2), 3)))"),
    ("award approach", f"award norm(change(((1, 2), 3)))"),
    ("award approach", "award 1 when ((1, 2), 3) == ((1, 2), 3)"),
])
def test_a_constant_vector_of_vectors_is_a_type_error(edit):
    found = errors(edit)
    assert {d.code for d in found} == {"E030"}
    assert "a vector's parts must be scalars, but this is a vector" in found[0].message


@pytest.mark.parametrize("amount, code", [
    ("(1, 2) ** 2", "E030"), ("1 when (1, 2) < 3", "E030"), ("1 when 1 < (1, 2)", "E030"),
    ("change(1 < 2)", "E037"), ("twice((1, 2))", "E037"), ("(1 < 2) + 1", "E030"),
])
def test_constant_operands_of_the_wrong_type_are_type_errors(amount, code):
    found = errors(("const bonus = 10", "const bonus = 10\ndef twice(x) = x < 1"), ("award approach", f"award {amount}"))
    assert code in [d.code for d in found]
    assert found[0].span.line == 37


@pytest.mark.parametrize("value, code", [
    ("(1, 2)", "E033"), ("1 < 2", "E033"), ("t * 2", "E038"), ("nosuch + 1", "E020"), (NESTED, "E030"),
])
@pytest.mark.parametrize("where, old", [("strategy", "hidden 10 episodes 4"), ("line", "on drive_env")])
def test_a_setting_that_is_no_number_is_refused_not_left_out(value, code, where, old):
    """Training would have taken the default in place of a setting that folds to no number."""
    new = f"hidden 10 episodes {value}" if where == "strategy" else f"on drive_env episodes {value}"
    found = errors((old, new))
    assert code in [d.code for d in found]
    assert found[0].span.line == (29 if where == "strategy" else 41)


# ------------------------------------------------------------ values printed exactly


@pytest.mark.parametrize("edit, code, text", [
    (("pass rate 0.5", "pass rate 1.0000001"), "E060", "= 1.0000001 is out of range: it must be in (0, 1]"),
    (("steps 400", "steps 400.0000000001"), "E061", "must be a whole number, not 400.0000000001"),
    (("approach: award approach", "approach: award potential(t, 1 + 1e-15)"), "E060",
     "the discount of `potential` is 1.000000000000001"),
    (("hidden 10 episodes 4", "hidden 10 episodes 4 seed 2147483647.6"), "E061", "not 2147483647.6"),
    (("hidden 10 episodes 4", "hidden 10.000001 episodes 4"), "E060", "`hidden` = 10.000001 is out of range"),
    (("    expert strombom", '    expert strombom\n    reproduces "p" success drive = 1.0000001'), "E081",
     "is 1.0000001: a success rate"),
    (("award approach", "award (-8) ** (1 / 3)"), "E062", "`(-8) ** 0.3333333333333333` is nan"),
])
def test_a_value_in_a_message_is_printed_exactly(edit, code, text):
    found = [d for d in errors(edit) if d.code == code]
    assert found and text in found[0].message, [d.message for d in found]


def test_a_share_suggested_for_a_percentage_is_exact():
    found = errors(("    expert strombom", '    expert strombom\n    reproduces "p" success drive = 1.0000001'))
    assert "drive = 0.010000001 for 1.0000001%" in found[0].hints[0]


def test_a_number_setting_given_a_word_is_shown_a_number_even_without_a_default():
    found = errors(("on drive_env", "on drive_env until soon"))
    assert found[0].code == "E056" and found[0].hints[0] == "write for example `until 1`"
