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


# ---------------------------------------------------------------- a name means one row

SHIPPED = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")


@pytest.mark.parametrize("old, new, name", [
    ("as drive_around after drive", "as baseline after drive", "baseline"),
    ("on drive_env\n", "on drive_env as expert\n", "expert"),
    ("as collect_anywhere after", "as hierarchy after", "hierarchy"),
    ("as drive_handover after", "as concurrent after", "concurrent"),
])
def test_a_formative_line_may_not_take_a_summative_rows_name(old, new, name):
    text = SHIPPED.replace(old, new, 1)
    assert text != SHIPPED
    found = [d for d in check(parse(text, "s.curric")) if d.code == "E024"]
    line = next(n for n, s in enumerate(text.splitlines(), 1) if f"as {name}" in s)
    assert [(d.span.line, d.span.column) for d in found] == [(line, text.splitlines()[line - 1].index(
        f"as {name}") + 4)]
    assert f"the formative line `{name}` takes the name of a summative row" == found[0].message
    assert "`as NAME`" in found[0].hints[-1]


def test_a_line_called_after_an_instruction_named_like_a_summative_row_is_refused_too():
    text = SHIPPED.replace("instruction drive teaches", "instruction expert teaches").replace(
        "train driving with drive on drive_env\n", "train driving with expert on drive_env\n")
    found = [d for d in check(parse(text, "s.curric")) if d.code == "E024"]
    assert len(found) == 1 and "a line without `as` is called after its instruction" in found[0].message


def _evaluation(tmp_path, source: str, rows: list[tuple[str, str, str]]) -> Path:
    """An evaluation directory of summary.json and curriculum.curric alone: rows (key, kind, instruction), each
    with 7 of 10 runs successful."""
    import json

    summary = {"schema_version": 2, "seeds": list(range(1, 11)), "rows": [
        {"key": key, "kind": kind, "label": key.replace("/", " "), "instruction": instruction, "evaluated_runs": 10,
         "successful_runs": 7, "success_rate": 0.7, "ci95": [0.4, 0.9], "runs": 10} for key, kind, instruction in rows]}
    (tmp_path / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
    (tmp_path / "curriculum.curric").write_text(source, encoding="utf-8")
    return tmp_path


def _paper_column(tmp_path, source, rows):
    """The paper's rate beside each row of the verdict, as the Markdown and the HTML page show it."""
    import re

    from curricdsl.report import html, markdown, verdict
    from curricdsl.report.document import Document
    from curricdsl.report.load import load
    from curricdsl.report.paper import paper_of

    evaluation = load(_evaluation(tmp_path, source, rows))
    doc = Document("t", verdict.blocks(evaluation, [], paper_of(evaluation.source)))
    md = {cells[0]: cells[3] for cells in (
        [c.strip() for c in line.strip("|").split(" | ")] for line in markdown.render(doc).splitlines()
        if line.startswith("| [")) if len(cells) == 5}
    page = {m[0]: m[1] for m in re.findall(r'<tr[^>]*><td><a href="#[^"]+">([^<]+)</a></td><td>[^<]*</td><td>[^<]*'
                                           r'</td><td>([^<]*)</td>', html.render(doc))}
    labels = [r.label for r in evaluation.rows]
    return {label: md.get(next(k for k in md if k.startswith(f"[{label}]"))) for label in labels}, page


SHIPPED_ROWS = [("formative/collect", "formative", "collect"), ("formative/drive", "formative", "drive"),
                ("formative/collect_literal", "formative", "collect_literal"),
                ("formative/collect_anywhere", "formative", "collect"),
                ("formative/drive_around", "formative", "drive"), ("formative/drive_handover", "formative", "drive"),
                ("summative/hierarchy", "hierarchy", ""), ("summative/concurrent", "concurrent", "concurrent"),
                ("summative/baseline", "baseline", "eq1"), ("summative/expert", "expert", ""),
                ("summative/concurrent@far_env", "concurrent", "concurrent"),
                ("summative/baseline@far_env", "baseline", "eq1")]


def test_the_report_shows_each_rate_beside_its_own_row_alone(tmp_path):
    md, page = _paper_column(tmp_path, SHIPPED, SHIPPED_ROWS)
    expected = {"formative collect": "90%", "formative drive": "80%", "summative concurrent": "50%",
                "summative baseline": "20%"}
    assert md == {label: expected.get(label, "not given") for label in md}
    assert page == md


def test_a_rate_of_a_named_line_stands_beside_that_line(tmp_path):
    source = SHIPPED.replace("success collect = 0.9, drive = 0.8", "success collect_anywhere = 0.9, "
                             "drive_around = 0.3")
    assert not [d for d in check(parse(source)) if d.severity == "error"]
    md, page = _paper_column(tmp_path, source, SHIPPED_ROWS)
    assert (md["formative drive_around"], md["formative drive"], md["formative drive_handover"]) == \
        ("30%", "not given", "not given")
    assert (md["formative collect_anywhere"], md["formative collect"]) == ("90%", "not given")
    assert page == md
