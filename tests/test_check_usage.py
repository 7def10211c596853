"""Warnings: unused const, def, let and instruction; skills without objectives; objectives never assessed."""

from __future__ import annotations

from pathlib import Path

from curricdsl.check import check
from curricdsl.syntax import parse

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")


def warnings(text: str) -> list[tuple[str, str]]:
    return [(d.code, d.message.split("`")[1]) for d in check(parse(text)) if not d.is_error]


def test_warnings_do_not_make_errors():
    text = TUTORIAL.replace("const bonus = 10", "const bonus = 10\nconst spare = 1\ndef twice(x) = 2 * x")
    diagnostics = check(parse(text))
    assert diagnostics and all(d.severity == "warning" for d in diagnostics)
    assert warnings(text) == [("W001", "spare"), ("W002", "twice")]


def test_used_through_a_def_or_a_const_counts_as_used():
    text = TUTORIAL.replace("const bonus = 10", "const base = 5\nconst bonus = 2 * base\ndef twice(x) = 2 * x\n"
                                                "def quad(x) = twice(twice(x))").replace(
        "award approach\n", "award quad(approach)\n")
    assert warnings(text) == []


def test_unused_instruction_and_let():
    text = TUTORIAL + "\ninstruction idle teaches driving:\n    let unused = 1\n    award 1 when force\n"
    assert warnings(text) == [("W003", "idle"), ("W006", "unused")]


def test_revision_used_in_formative_uses_nothing_extra():
    text = TUTORIAL + '\nrevise drive as drive_v2:\n    remove done\n'
    assert warnings(text) == [("W003", "drive_v2")]
    text = text.replace("    train driving with drive on drive_env\n",
                        "    train driving with drive on drive_env\n    train driving with drive_v2 on drive_env\n")
    assert warnings(text) == []


def test_revision_that_orphans_a_let_warns_once_at_the_revision():
    text = TUTORIAL + '\nrevise drive as drive_v2:\n    remove approach\n'  # the rule `approach`, not the let
    text = text.replace("    train driving with drive on drive_env\n",
                        "    train driving with drive on drive_env\n    train driving with drive_v2 on drive_env\n")
    found = [d for d in check(parse(text)) if d.code == "W006"]
    revision_line = text.count("\n", 0, text.index("revise drive as")) + 1
    assert [(d.message, d.span.line) for d in found] == [
        ("let `approach` is no longer used in `drive_v2` after its edits", revision_line)]
    assert any("remove approach" in h for h in found[0].hints)
    # removing the let as well (a label is looked up first, so the second `remove approach` finds the let) is clean
    assert warnings(text.replace("    remove approach\n", "    remove approach\n    remove approach\n")) == []


def test_objectives_and_their_assessment():
    two = TUTORIAL.replace("    skill driving measure dist(gcm, goal)",
                           "    skill driving measure dist(gcm, goal)\n    skill collecting measure furthest_dist")
    assert warnings(two) == [("W004", "collecting")]
    assert warnings(two + '\nobjective collecting: "Gathers."\n') == [("W005", "collecting")]


def test_a_const_named_alone_as_a_setting_counts_as_used():
    # a setting's value that is one name is read by the strategy pass, not the names pass: it warned W001
    text = TUTORIAL.replace("const bonus = 10", "const bonus = 10\nconst pop = 20\nconst gens = 5\nconst hid = 8") \
        .replace("population 20", "population pop").replace("hidden 10", "hidden hid") \
        .replace("train driving with drive on drive_env", "train driving with drive on drive_env generations gens")
    assert warnings(text) == []
