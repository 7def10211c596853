"""Golden diagnostics: each bad curriculum under tests/golden/diagnostics pins the code, line and column (and
the full rendered text) of what `check` reports. CURRICDSL_REGEN=1 rewrites the .expected files."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from curricdsl.check import check
from curricdsl.diagnostics import render_all
from curricdsl.syntax import CurricSyntaxError, parse_bytes

GOLDEN = Path(__file__).parent / "golden" / "diagnostics"
CASES = sorted(GOLDEN.glob("*.curric"))
REGEN = os.environ.get("CURRICDSL_REGEN") == "1"
_HEAD = re.compile(r"^(?P<file>[^:\n]+):(?P<line>\d+):(?P<col>\d+): (?P<sev>error|warning)\[(?P<code>[EW]\d{3})\]",
                   re.M)


def diagnose(path: Path) -> tuple[list, str]:
    data = path.read_bytes()
    try:
        diagnostics = check(parse_bytes(data, path.name))
    except CurricSyntaxError as exc:
        diagnostics = exc.diagnostics
    return diagnostics, render_all(diagnostics, {path.name: data.decode("utf-8", errors="replace")}) + "\n"


def test_there_are_at_least_forty_distinct_bad_curricula():
    assert len(CASES) >= 40
    assert len({p.read_bytes() for p in CASES}) == len(CASES)


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_golden(path: Path):
    intended = path.stem.split("_", 1)[0]
    diagnostics, text = diagnose(path)
    # the code the case is named after is reported, whatever the golden file says
    assert intended in {d.code for d in diagnostics}, text
    expected_path = path.with_suffix(".expected")
    if REGEN or not expected_path.exists():
        expected_path.write_text(text, encoding="utf-8")
    expected = expected_path.read_text(encoding="utf-8")
    pinned = [(m["code"], int(m["line"]), int(m["col"])) for m in _HEAD.finditer(expected)]
    found = [(d.code, d.span.line, d.span.column) for d in diagnostics]
    assert found == pinned
    assert text == expected
