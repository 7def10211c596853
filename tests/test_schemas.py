"""The documented schemas hold the real outputs: summary.json (docs/runs.md), `check --format json`
(docs/schemas.md), and the table of diagnoses (docs/reports.md)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from curricdsl.cli import main

ROOT = Path(__file__).resolve().parents[1]


def tables(path: Path, heading: str) -> list[dict[str, str]]:
    """The Markdown tables under `heading` (up to the next heading of its level), as {first cell: row text}."""
    text = path.read_text(encoding="utf-8")
    level = heading.split()[0]
    start = text.index(heading + "\n")
    end = text.find(f"\n{level} ", start + len(heading))
    out, current = [], None
    for line in text[start:end if end > 0 else None].splitlines():
        if line.startswith("|---"):
            continue
        if line.startswith("|"):
            if current is None:
                current = {}
                out.append(current)
                continue  # the header
            cells = [c.strip() for c in line.strip("|").split("|")]
            current[cells[0]] = line
        else:
            current = None
    return out


def fields(table: dict[str, str]) -> set[str]:
    return {name.strip("` ") for cell in table for name in cell.split(",")}


def test_summary_json_has_the_documented_fields(smoke_evaluation):
    out, _ = smoke_evaluation
    summary = json.loads((out / "summary.json").read_text())
    top, row, diagnosis = tables(ROOT / "docs" / "runs.md", "## summary.json")
    assert fields(top) == set(summary)
    assert summary["schema_version"] == 2
    for entry in summary["rows"]:
        assert fields(row) == set(entry)
        seeds = [r["seed"] for r in entry["pass_rates"]]
        assert seeds == sorted(seeds) and all(set(r) == {"seed", "pass_rate", "success"} for r in entry["pass_rates"])
    assert summary["diagnoses"]
    names = re.findall(r"`(\w+)`", diagnosis["`name`"])
    for d in summary["diagnoses"]:
        assert fields(diagnosis) == set(d)
        assert d["name"] in names and d["verdict"] in ("fault", "ok")
        assert d["row"] in {r["key"] for r in summary["rows"]}


def test_check_json_has_the_documented_fields_and_counts_code_points(tmp_path, capsys):
    source = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    line = '    reproduces "é🐑 a paper" success drvie = 0.5'
    bad = source.replace("    expert strombom\n", "    expert strombom\n" + line + "\n", 1)
    path = tmp_path / "bad.curric"
    path.write_text(bad, encoding="utf-8")
    assert main(["check", "--format", "json", str(path)]) == 1
    found = json.loads(capsys.readouterr().out)
    diagnostic, span = tables(ROOT / "docs" / "schemas.md", "## `curricc check --format json`")
    assert found
    for d in found:
        assert fields(diagnostic) == set(d)
        assert fields(span) == set(d["span"])
        assert d["severity"] in ("error", "warning") and isinstance(d["hints"], list)
        for r in d["related"]:
            assert set(r) == {"message", "span"} and set(r["span"]) == fields(span)
    e080 = next(d for d in found if d["code"] == "E080")
    number = bad.splitlines().index(line) + 1
    column = line.index("drvie") + 1  # code points: é is 2 bytes in UTF-8, 🐑 is 4 bytes and 2 UTF-16 units
    assert (e080["span"]["line"], e080["span"]["column"], e080["span"]["end_column"]) == (number, column, column + 5)
    assert line.encode("utf-8").index(b"drvie") + 1 != column


def test_check_json_of_a_clean_file_is_an_empty_list(capsys):
    assert main(["check", "--format", "json", str(ROOT / "curricula" / "tutorial.curric")]) == 0
    assert json.loads(capsys.readouterr().out) == []


def test_the_diagnoses_table_of_reports_md_is_the_code_s(tmp_path):
    from curricdsl.diagnose import DIAGNOSES

    (table,) = [t for t in tables(ROOT / "docs" / "reports.md", "## Diagnoses") if "`farming`" in t]
    assert list(table) == [f"`{d.name}`" for d in DIAGNOSES]
    for d in DIAGNOSES:
        cells = [c.strip() for c in table[f"`{d.name}`"].strip("|").split("|")]
        assert cells[1:] == [d.title, d.measures, d.fires], d.name
