"""Names: references resolve, with 'did you mean' hints; duplicates point at both places."""

from __future__ import annotations

from pathlib import Path

from curricdsl.check import check
from curricdsl.syntax import parse

TUTORIAL = (Path(__file__).resolve().parents[1] / "curricula" / "tutorial.curric").read_text(encoding="utf-8")


def problems(text: str, code: str):
    return [d for d in check(parse(text, "t.curric")) if d.code == code]


def test_misspelt_vocabulary_name_suggests_the_right_one():
    (d,) = problems(TUTORIAL.replace("(gcm - goal) / L", "(gmc - goal) / L"), "E020")
    assert "`gmc`" in d.message and "did you mean `gcm`?" in d.hints
    assert (d.span.line, d.span.column, d.span.end_column - d.span.column) == (14, 34, 3)


def test_misspelt_let_and_const_suggest_them():
    text = TUTORIAL.replace("approach: award approach", "approach: award aproach").replace(
        "award bonus * (T - t)", "award bonsu * (T - t)")
    hints = {d.message.split("`")[1]: d.hints for d in problems(text, "E020")}
    assert "did you mean `approach`?" in hints["aproach"] and "did you mean `bonus`?" in hints["bonsu"]


def test_lets_of_one_instruction_are_invisible_in_another():
    text = TUTORIAL + "\ninstruction other teaches driving:\n    award approach\n"
    (d,) = problems(text, "E020")
    assert "instruction `other`" in d.message


def test_def_parameters_are_visible_only_in_the_def():
    text = TUTORIAL + "\ndef gain(x) = 2 * x\nconst k = gain(1) + x\n"
    found = problems(text, "E020")
    assert [d.span.line for d in found] == [TUTORIAL.count("\n") + 3]


def test_duplicate_points_at_both_definitions():
    text = TUTORIAL + '\nassessment drive_env:\n    start sheep at (1, 1)\n    steps 5\n    pass when force\n'
    (d,) = problems(text, "E024")
    assert d.span.line == TUTORIAL.count("\n") + 2
    ((what, first),) = d.related
    assert first.line == TUTORIAL.splitlines().index("assessment drive_env:") + 1 and "first" in what


def test_skill_paths_resolve_by_suffix_and_ambiguity_is_reported():
    text = TUTORIAL.replace("    skill driving measure dist(gcm, goal)",
                            "    skill driving:\n        skill reach measure dist(shepherd, drive_point)\n"
                            "    skill collecting:\n        skill reach measure dist(shepherd, collect_point)")
    text = text.replace("objective driving:", "objective driving.reach:")
    assert problems(text, "E029") == [] and problems(text, "E021") == []
    (d,) = problems(text.replace("objective driving.reach:", "objective reach:"), "E029")
    assert "`driving.reach`" in d.message and "`collecting.reach`" in d.message


def test_unknown_skill_lists_or_suggests_skills():
    (d,) = problems(TUTORIAL.replace("train driving with", "train drivin with"), "E021")
    assert "did you mean `driving`?" in d.hints


def test_a_const_may_not_take_a_vocabulary_or_builtin_name():
    for name in ("gcm", "dist", "pi"):
        (d,) = problems(TUTORIAL.replace("const bonus = 10", f"const {name} = 10\nconst bonus = 10"), "E024")
        assert f"`{name}`" in d.message


def test_calling_a_value_and_an_unknown_function():
    (d,) = problems(TUTORIAL.replace("change(dist(gcm, goal))", "chnage(dist(gcm, goal))"), "E035")
    assert "did you mean `change`?" in d.hints
    (d,) = problems(TUTORIAL.replace("change(dist(gcm, goal))", "bonus(2)"), "E035")
    assert "value, not a function" in d.message


def test_an_instruction_called_concurrent_is_refused_by_check_not_first_by_compile():
    text = TUTORIAL.replace("instruction drive teaches", "instruction concurrent teaches").replace(
        "train driving with drive on", "train driving with concurrent on")
    (d,) = problems(text, "E024")
    assert "reserved" in d.message and d.span.line == text.splitlines().index(
        next(l for l in text.splitlines() if l.startswith("instruction concurrent"))) + 1
    assert d.span.column == len("instruction ") + 1
