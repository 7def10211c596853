"""The goal's `reproduces` line: parsed with its positions, printed back by fmt, checked against the rows of the
evaluation (E080, E081); the report reads it (tests/test_report_verdict.py)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curricdsl.check import check
from curricdsl.syntax import ast as A
from curricdsl.syntax import formatter, parse

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
GOAL = "    world strombom(N = 10, n = 9)\n    expert strombom\n"


def with_line(line: str, source: str = TUTORIAL) -> str:
    assert GOAL in source
    return source.replace(GOAL, GOAL + line + "\n", 1)


def test_the_line_parses_into_the_goal_with_positions():
    text = with_line('    reproduces "A paper, Table 1" success drive = 0.8')
    goal = parse(text, "t.curric").goal
    r = goal.reproduces
    assert isinstance(r, A.Reproduces) and r.paper == "A paper, Table 1"
    assert [(x.row, x.rate) for x in r.rates] == [("drive", 0.8)]
    line = text.splitlines().index('    reproduces "A paper, Table 1" success drive = 0.8') + 1
    assert (r.span.line, r.span.column) == (line, 5)
    at = text.splitlines()[line - 1].index("drive") + 1
    assert (r.rates[0].row_span.line, r.rates[0].row_span.column, r.rates[0].row_span.end_column) == (line, at, at + 5)
    assert goal.extra == ()
    assert check(parse(text, "t.curric")) == []


def test_keywords_are_row_names_there_and_rates_may_be_left_out():
    shipped = parse((ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8"))
    assert [x.row for x in shipped.goal.reproduces.rates] == ["collect", "drive", "concurrent", "baseline"]
    bare = parse(with_line('    reproduces "Another paper"'))
    assert bare.goal.reproduces.rates == ()


def test_a_second_line_is_refused_like_a_second_world():
    text = with_line('    reproduces "A"\n    reproduces "B"')
    codes = [d.code for d in check(parse(text, "t.curric"))]
    assert codes == ["E050"]


@pytest.mark.parametrize("line, code, where", [
    ('    reproduces "P" success drvie = 0.5', "E080", "drvie"),
    ('    reproduces "P" success hierarchy = 0.5', "E080", "hierarchy"),  # the tutorial has no summative
    ('    reproduces "P" success drive = 0.5, drive = 0.6', "E080", "drive = 0.6"),
    ('    reproduces "P" success drive = 1.5', "E081", "drive"),
])
def test_bad_rates_are_refused_at_their_place(line, code, where):
    text = with_line(line)
    found = check(parse(text, "t.curric"))
    number = text.splitlines().index(line) + 1
    assert [(d.code, d.span.line, d.span.column) for d in found] == [(code, number, line.index(where) + 1)]


ROWS = ("collect", "drive", "collect_literal", "drive_quiet", "hierarchy", "concurrent", "baseline", "expert")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(ROWS), unique=True, max_size=8),
       st.lists(st.floats(0, 1, allow_nan=False), min_size=8, max_size=8),
       st.text(st.characters(blacklist_categories=("Cc", "Cs"), blacklist_characters='\n\r\x0b\x0c\x1c\x1d\x1e\x85'
                             '\u2028\u2029'), max_size=30))
def test_fmt_prints_the_line_back_to_the_same_ast(rows, rates, paper):
    source = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
    old = next(line for line in source.splitlines() if line.strip().startswith("reproduces"))
    quoted = formatter.string(paper)
    new = f"    reproduces {quoted}" + (" success " + ", ".join(f"{r} = {formatter.number(v)}"
                                                               for r, v in zip(rows, rates)) if rows else "")
    text = source.replace(old, new)
    printed = formatter.format_source(text)
    assert formatter.format_source(printed) == printed
    again = parse(printed)
    r = again.goal.reproduces
    assert r.paper == paper
    assert [(x.row, x.rate) for x in r.rates] == list(zip(rows, rates))
    assert not [d for d in check(again) if d.code in ("E080", "E081")]
