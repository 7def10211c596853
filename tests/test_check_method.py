"""Method rules of the Dick-and-Carey model."""

from __future__ import annotations

from pathlib import Path

from curricdsl.check import check
from curricdsl.syntax import parse

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
SHEPHERDING = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")


def codes(text: str) -> list[str]:
    return [d.code for d in check(parse(text, "t.curric"))]


def test_every_required_step_is_asked_for():
    minimal = 'curriculum x "t"\n'
    found = [d for d in check(parse(minimal)) if d.code == "E049"]
    named = " ".join(d.message for d in found)
    for section in ("goal", "analysis", "entry", "strategy", "formative", "instruction", "assessment"):
        assert section in named


def test_leaf_skills_must_be_measurable_composites_need_not():
    text = SHEPHERDING.replace("skill reach measure dist(shepherd, collect_point)", "skill reach")
    found = [d for d in check(parse(text)) if d.code == "E040"]
    assert len(found) == 1 and "collecting.reach" in found[0].message
    assert "E040" not in codes(SHEPHERDING)


def test_the_hierarchy_composes_trained_skills_only():
    text = "".join(line for line in SHEPHERDING.splitlines(keepends=True)
                   if not line.startswith("    train driving with"))
    found = [d for d in check(parse(text)) if d.code == "E043"]
    assert len(found) == 1 and "`shepherding.driving`" in found[0].message


def test_an_instruction_trains_the_skill_it_teaches():
    text = SHEPHERDING.replace("train driving with drive on drive_env", "train driving with collect on drive_env")
    assert "E048" in codes(text)


def test_entry_fits_the_learner():
    assert "E047" in codes(TUTORIAL.replace("act heading in [0, 2 * pi], speed in [0, 1]", "act speed in [0, 1]"))
    assert "E047" in codes(TUTORIAL.replace("sense (shepherd - gcm) / L", "sense force"))
    assert "E047" not in codes(TUTORIAL)


def test_assessments_need_start_steps_and_pass():
    text = TUTORIAL.replace("    steps 400\n", "").replace("    start sheep clustered in disc(100, 100, 5); "
                                                             "shepherd at (115, 115)\n", "")
    assert codes(text).count("E050") == 2


def test_start_places_sheep_and_one_shepherd():
    base = "start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)"
    assert "E051" in codes(TUTORIAL.replace(base, "start shepherd at (115, 115)"))
    assert "E051" in codes(TUTORIAL.replace(base, base + "; shepherd at (1, 1)"))
    assert "E051" in codes(TUTORIAL.replace(base, "start sheep clustered in disc(100, 100, 5); shepherd at [(1, 1)]"))


def test_revisions_must_name_existing_instructions_and_rules():
    text = SHEPHERDING.replace("revise drive as drive_quiet", "revise drvie as drive_quiet")
    assert "E022" in codes(text)
    text = SHEPHERDING.replace("    remove disrupt", "    remove 42")
    found = [d for d in check(parse(text)) if d.code == "E053"]
    assert found and "1 to 8" in found[0].hints[0]


def test_the_summative_expert_must_be_the_goals():
    text = SHEPHERDING.replace("    expert strombom\n\n# ----", "\n# ----", 1)
    assert "E027" in codes(text)


def test_revision_cycles_are_reported_not_followed_forever():
    text = SHEPHERDING + "\nrevise r2 as r1:\n    remove 1\nrevise r1 as r2:\n    remove 1\n" \
                         "revise r1 as r3:\n    remove 1\n"
    found = codes(text)
    assert "E022" in found


def test_a_network_limit_given_twice_is_refused_whichever_is_larger():
    """The first limit used to win silently when it was the larger one (the reverse order gave E060)."""
    for limits in ("    network hidden <= 10\n    network hidden <= 9\n", "    network hidden <= 10, hidden <= 9\n",
                   "    network hidden <= 9\n    network hidden <= 10\n"):
        found = [d for d in check(parse(TUTORIAL.replace("    network hidden <= 10\n", limits), "t.curric"))
                 if d.is_error]
        assert [d.code for d in found if d.code != "E060"] == ["E024"]
        twice = next(d for d in found if d.code == "E024")
        assert "given twice" in twice.message and twice.span.line == (17 if limits.count("network") == 2 else 16)
        assert twice.related[0][1].line == 16
