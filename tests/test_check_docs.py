"""Every code the checker and the parser can emit is documented in docs/errors.md, and nothing else is."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def emitted_codes() -> set[str]:
    codes = set()
    for folder in ("syntax", "check"):
        for path in (ROOT / "curricdsl" / folder).glob("*.py"):
            codes |= set(re.findall(r'"([EW]0\d\d)"', path.read_text(encoding="utf-8")))
    return codes


def documented_codes() -> set[str]:
    text = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    return set(re.findall(r"^### ([EW]0\d\d):", text, re.M))


def test_every_emitted_code_is_documented():
    emitted = emitted_codes()
    assert len(emitted) > 40
    assert emitted - documented_codes() == set()


def test_no_stale_codes_in_the_docs():
    assert documented_codes() - emitted_codes() == set()


def test_each_documented_code_has_an_example_and_a_fix():
    text = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    for block in re.split(r"^### ", text, flags=re.M)[1:]:
        code = block[:4]
        assert "Fix" in block, code
        assert "\n    " in block or code == "E009", code  # an indented example


def test_every_code_has_a_golden_case():
    golden = {p.name[:4] for p in (ROOT / "tests" / "golden" / "diagnostics").glob("*.curric")}
    assert emitted_codes() - golden == set()


def test_what_the_language_guide_says_an_assessment_may_leave_out_checks_clean():
    """docs/language.md said `steps` may be left out (`steps 1000`), which check refuses (E050)."""
    from curricdsl.check import check
    from curricdsl.syntax import parse

    guide = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    sentence = re.search(r"Left out: (.*?)[;(]", guide.split("### 5. Assessments", 1)[1], re.S).group(1)
    left_out = re.findall(r"`([a-z ]+?) [0-9.]+`", sentence)
    assert left_out and set(left_out) <= {"steps", "episodes", "pass rate"}
    tutorial = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    for statement in left_out:
        text = re.sub(rf"\n    {statement} [0-9.]+\n", "\n", tutorial, count=1)
        assert text != tutorial
        assert [d.code for d in check(parse(text)) if d.is_error] == [], statement
