"""Types: scalar, vector, boolean; arity; conditions; recursion among defs."""

from __future__ import annotations

from pathlib import Path

import pytest

from curricdsl.check import analyse, check
from curricdsl.syntax import parse

TUTORIAL = (Path(__file__).resolve().parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")


def codes_for(amount: str) -> list[str]:
    text = TUTORIAL.replace("award -2 * change(dist(gcm, goal))", f"award {amount}")
    return [d.code for d in check(parse(text)) if d.is_error]


@pytest.mark.parametrize("amount", [
    "norm(gcm - goal)", "dist(gcm, goal) * 2", "-dist(gcm, goal)", "norm(2 * unit(gcm) / 3)",
    "angle(heading(shepherd), bearing(shepherd, goal))", "heading(prev(shepherd))", "max(1, 2, t)",
    "clip(t / T, 0, 1)", "norm(change(gcm))", "norm(prev(gcm - goal))", "atan2(1, 2) ** 2",
    "sqrt(abs(exp(log(cos(sin(t))))))", "norm((1, t))",
])
def test_well_typed_amounts(amount):
    assert codes_for(amount) == []


@pytest.mark.parametrize("amount, code", [
    ("gcm + 1", "E030"), ("gcm * goal", "E030"), ("1 / gcm", "E030"), ("gcm ** 2", "E030"),
    ("-force", "E030"), ("force + 1", "E030"), ("norm((force, 1))", "E030"),
    ("dist(gcm)", "E031"), ("min(1)", "E031"), ("prev(1, 2)", "E031"),
    ("gcm", "E033"), ("force", "E033"), ("dist(1, 2)", "E037"), ("abs(gcm)", "E037"),
    ("change(force)", "E037"), ("heading(gcm)", "E039"), ("heading(1)", "E039"),
])
def test_ill_typed_amounts(amount, code):
    assert code in codes_for(amount)


@pytest.mark.parametrize("cond, code", [("t", "E032"), ("gcm", "E032"), ("force and 1", "E030"),
                                        ("not t", "E030"), ("gcm < goal", "E030")])
def test_conditions_must_be_boolean(cond, code):
    text = TUTORIAL.replace("when dist(gcm, goal) <= goal_radius\n\nformative", f"when {cond}\n\nformative")
    assert code in [d.code for d in check(parse(text))]


def test_a_type_error_is_reported_once_not_for_every_enclosing_expression():
    assert codes_for("(gcm + 1) * 2 + 3 - 4") == ["E030"]


def test_def_result_types_flow_into_calls():
    text = TUTORIAL.replace("const bonus = 10", "const bonus = 10\ndef toward(x) = unit(gcm - goal) * x")
    ctx = analyse(parse(text.replace("award -2 * change(dist(gcm, goal))", "award norm(toward(2))")))
    assert [d.code for d in ctx.diagnostics if d.is_error] == []
    ctx = analyse(parse(text.replace("award -2 * change(dist(gcm, goal))", "award toward(2)")))
    assert "E033" in [d.code for d in ctx.diagnostics]
    ctx = analyse(parse(text.replace("award -2 * change(dist(gcm, goal))", "award norm(toward(gcm))")))
    assert "E037" in [d.code for d in ctx.diagnostics]


def test_recursion_among_defs_is_found_with_its_chain():
    text = TUTORIAL + "\ndef a(x) = b(x)\ndef b(x) = c(x) + 1\ndef c(x) = a(x)\nconst k = 1\n"
    found = [d for d in check(parse(text)) if d.code == "E034"]
    assert len(found) == 1 and "a -> b -> c -> a" in found[0].message


SHEPHERDING = (Path(__file__).resolve().parents[1] / "curricula" / "shepherding.curric").read_text(encoding="utf-8")


@pytest.mark.parametrize("switch, codes", [
    ("collect when furthest_dist > f_N else drive", []),
    ("collect when prev(furthest_dist) > f_N and force else drive", []),
    ("collect when furthest_dist else drive", ["E032"]),  # a scalar, not a condition
    ("collect when furthest_dst > f_N else drive", ["E020"]),
    ("collect when furthest_dist > f_N else drivee", ["E022"]),
])
def test_a_switched_concurrent_condition_is_checked_like_a_selector(switch, codes):
    text = SHEPHERDING.replace("    concurrent collect_once + drive_once\n", f"    concurrent {switch}\n")
    assert switch in text
    assert [d.code for d in check(parse(text)) if d.is_error] == codes
