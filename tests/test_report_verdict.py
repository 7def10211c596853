"""The report's verdict and diagnoses, built from a smoke evaluation; the same report from a run store whose
recomputable files were deleted; paper names only where the curriculum reproduces a paper; figures with
colour bars, units and alt texts, and no still twice."""

from __future__ import annotations

import json
import re
import shutil
from html.parser import HTMLParser

import numpy as np
import pytest

from curricdsl.evaluate.stats import fisher_exact
from curricdsl.report import sections
from curricdsl.report.document import Animation, Heading, Image, Table
from curricdsl.report.load import load

BULK = ("episodes.npz", "summative_episodes.npz", "generations.npz", "checkpoint.npz", "attribution.npz")


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


@pytest.fixture(scope="module")
def evaluation_dir(smoke_evaluation, tmp_path_factory):
    source, _ = smoke_evaluation
    out = tmp_path_factory.mktemp("verdict") / "evaluation"
    shutil.copytree(source, out, ignore=shutil.ignore_patterns("report"))
    return out


@pytest.fixture(scope="module")
def document(evaluation_dir):
    return sections.build(load(evaluation_dir), animate=False)


@pytest.fixture
def no_drawing(monkeypatch):
    """Figures built but not drawn (drawing is most of a report's time): for tests of the words and tables."""
    from curricdsl.report import diagnoses, figures

    def png(fig, dpi=100):
        figures.pyplot().close(fig)
        return b"not drawn"

    monkeypatch.setattr(figures, "png", png)
    monkeypatch.setattr(diagnoses, "png", png)


def without_bulk(source, target):
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("report", *BULK))
    assert not [p for p in target.rglob("*") if p.name in BULK]
    return target


def blocks_between(doc, anchor: str):
    start = next(i for i, b in enumerate(doc.blocks) if isinstance(b, Heading) and b.anchor == anchor)
    end = next((i for i, b in enumerate(doc.blocks[start + 1:], start + 1) if isinstance(b, Heading) and b.level == 2),
               len(doc.blocks))
    return doc.blocks[start + 1:end]


def test_the_replay_gives_back_the_deleted_files_bit_for_bit(evaluation_dir, tmp_path):
    from curricdsl.report.replayed import replay

    full = load(evaluation_dir)
    bare = load(without_bulk(evaluation_dir, tmp_path / "bare"))
    done = replay(bare)
    assert done.filled >= 8 and not done.problems and not done.error
    compared = 0
    for row, theirs in zip(bare.rows, full.rows):
        for run, stored in zip(row.runs, theirs.runs):
            assert run.status == stored.status
            for name in ("episodes", "generations", "attribution"):
                a, b = getattr(run, name), getattr(stored, name)
                assert (a is None) == (b is None), (row.key, name)
                if a is not None:
                    assert a.keys() == b.keys()
                    for key in a:
                        assert a[key].dtype == b[key].dtype and a[key].tobytes() == b[key].tobytes(), (row.key, key)
                    compared += 1
    assert compared >= 14


def test_a_report_without_the_recomputable_files_is_the_same_report(document, evaluation_dir, tmp_path, no_drawing):
    bare = sections.build(load(without_bulk(evaluation_dir, tmp_path / "bare")), animate=False)
    assert [type(b).__name__ for b in bare.blocks] == [type(b).__name__ for b in document.blocks]
    for ours, theirs in zip(bare.blocks, document.blocks):
        if isinstance(ours, (Image, Animation)):
            assert (ours.name, ours.caption, ours.alt) == (theirs.name, theirs.caption, theirs.alt)
        else:
            assert ours == theirs  # every number of every table, every finding


def test_the_verdict_comes_first_and_judges_every_row(document, evaluation_dir):
    evaluation = load(evaluation_dir)
    headings = [b for b in document.blocks if isinstance(b, Heading) and b.level == 2]
    assert headings[0].anchor == "verdict"
    verdict = blocks_between(document, "verdict")
    rows = next(b for b in verdict if isinstance(b, Table) and b.header[1] == "verdict")
    assert len(rows.rows) == len(evaluation.rows)
    for cells, row in zip(rows.rows, evaluation.rows):
        s = row.summary
        assert cells[0] == f"[{s['label']}](#{row.anchor})"
        assert cells[1] == ("passed" if s["successful_runs"] >= 0.5 * s["evaluated_runs"] else "failed")
        assert f"({s['successful_runs']}/{s['evaluated_runs']})" in cells[2]


def test_the_comparisons_carry_fisher_exact_p_values(document, evaluation_dir):
    evaluation = load(evaluation_dir)
    by_label = {r.label: r.summary for r in evaluation.rows}
    table = next(b for b in blocks_between(document, "verdict") if isinstance(b, Table) and b.header[0] == "comparison")
    compared = [cells[0].split(" against ") for cells in table.rows]
    assert ["hierarchy (collecting, driving)", "concurrent (collect_once + drive_once)"] in compared
    assert ["hierarchy (collecting, driving)", "expert (Strömbom)"] in compared
    # each summative assessment compares its own variants
    assert ["hierarchy (collecting, driving) on shepherd_far_env", "concurrent (collect_once + drive_once) on "
            "shepherd_far_env"] in compared
    for (a, b), cells in zip(compared, table.rows):
        x, y = by_label[a], by_label[b]
        p = fisher_exact(x["successful_runs"], x["evaluated_runs"], y["successful_runs"], y["evaluated_runs"])
        assert cells[2] == f"{p:.3g}"


def test_every_fault_in_the_verdict_links_to_its_evidence(document):
    anchors = {b.anchor for b in document.blocks if isinstance(b, Heading) and b.anchor}
    links = [link for b in document.blocks if isinstance(b, Table) for row in b.rows for c in row
             for link in re.findall(r"\]\(#([^)]+)\)", c)]
    assert links and set(links) <= anchors
    faults = next((b for b in blocks_between(document, "verdict") if isinstance(b, Table)
                   and b.header == ("diagnosis", "row", "what was found")), None)
    if faults is not None:
        for cells in faults.rows:
            anchor = re.search(r"\(#([^)]+)\)", cells[0]).group(1)
            evidence = blocks_between(document, "diagnoses")
            at = next(i for i, b in enumerate(evidence) if isinstance(b, Heading) and b.anchor == anchor)
            assert any("Suggested revision" in getattr(b, "text", "") for b in evidence[at:at + 4])


def test_summary_json_lists_the_diagnoses_the_report_shows(document, evaluation_dir):
    summary = json.loads((evaluation_dir / "summary.json").read_text())
    assert summary["schema_version"] == 2
    shown = {(cells[0], cells[2]) for b in blocks_between(document, "diagnoses") if isinstance(b, Table)
             and b.header == ("row", "value", "verdict", "what was found") for cells in b.rows}
    labels = {r["key"]: r["label"] for r in summary["rows"]}
    assert {(labels[d["row"]], d["verdict"]) for d in summary["diagnoses"]} == shown
    for d in summary["diagnoses"]:
        assert set(d) == {"name", "row", "value", "threshold", "verdict", "finding"}


def _text(doc) -> str:
    """The report's own words: no code, not the settings tables (their descriptions are the settings
    models' own, learn/problem.py's), and not the revisions' reasons (the curriculum's own, quoted)."""
    settings = set(map(id, blocks_between(doc, "settings")))
    parts = []
    for b in (b for b in doc.blocks if id(b) not in settings):
        if isinstance(b, Table):
            parts += [*b.header, b.caption, *(c for row in b.rows for c in row)]
        elif hasattr(b, "caption"):
            parts += [b.caption, getattr(b, "alt", "")]
        elif hasattr(b, "text") and not hasattr(b, "language") and not b.text.startswith("Why `"):
            parts.append(b.text)
    return "\n".join(parts)


def test_the_paper_is_named_only_when_the_curriculum_reproduces_it(document, evaluation_dir, tmp_path, no_drawing):
    text = _text(document)
    assert "Clayton and Abbass, IEEE CEC 2019, Table 1" in text
    rows = next(b for b in blocks_between(document, "verdict") if isinstance(b, Table) and b.header[1] == "verdict")
    paper = {cells[0]: cells[3] for cells in rows.rows}
    assert paper["[collecting (collect)](#formative-collect)"] == "90%"
    assert paper["[baseline (eq1)](#summative-baseline)"] == "20%"
    assert paper["[hierarchy (collecting, driving)](#summative-hierarchy)"] == "not given"
    # the same evaluation, its curriculum without the `reproduces` line: no paper anywhere
    plain = tmp_path / "plain"
    shutil.copytree(evaluation_dir, plain)
    source = (plain / "curriculum.curric").read_text(encoding="utf-8")
    (plain / "curriculum.curric").write_text(re.sub(r"\n *reproduces [^\n]*", "", source), encoding="utf-8")
    bare = sections.build(load(plain), animate=False)
    text = _text(bare)
    assert not re.search(r"paper|Clayton|Table 1|Figure \d", text), re.findall(r".{40}(?:paper|Figure).{20}", text)
    rows = next(b for b in blocks_between(bare, "verdict") if isinstance(b, Table) and b.header[1] == "verdict")
    assert len(rows.header) == 3


def test_every_figure_says_what_it_shows_and_no_still_is_shown_twice(document, evaluation_dir):
    from curricdsl.report import html

    images = [b for b in document.blocks if isinstance(b, Image)]
    for b in images:
        assert b.alt and len(b.alt) > 40 and not b.alt.endswith(".png"), b.name
    page = html.render(document)
    alts = re.findall(r'<img src="data:[^"]+" alt="([^"]*)"', page)
    assert len(alts) == len(images) + sum(isinstance(b, Animation) for b in document.blocks)
    sources = re.findall(r'<img src="(data:[^"]+)"', page)
    assert len(sources) == len(set(sources)), "the same image embedded twice"


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "a" and "href" in attrs:
            self.links.append(attrs["href"])
        if "id" in attrs:
            self.ids.add(attrs["id"])


def test_the_html_links_resolve_inside_the_page(document):
    from curricdsl.report import html

    parser = _Links()
    parser.feed(html.render(document))
    assert parser.links and all(link.startswith("#") for link in parser.links)
    assert {link[1:] for link in parser.links} <= parser.ids


def test_footprints_have_a_colour_bar_and_units(evaluation_dir):
    from curricdsl.report import maps

    evaluation = load(evaluation_dir)
    row = evaluation.row("formative/drive")
    fig = maps.footprint(row.label, [r.episodes for r in row.runs], "gcm", sections.world_of(evaluation))
    field, bar = fig.axes
    assert "world units" in field.get_xlabel() and "world units" in field.get_ylabel()
    assert "%" in bar.get_ylabel() and "log" in bar.get_ylabel()
    assert "cells of" in field.get_title()
    assert len(bar.get_yticks()) >= 2
    assert maps.log_ticks(0.03, 12.0) == [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0]


def test_pass_rates_are_in_numeric_seed_order_with_their_seeds(tmp_path):
    from curricdsl.evaluate.summary import pass_rates
    from curricdsl.report.tables import by_seed

    old = {"pass_rates": {"1": 0.5, "10": 0.25, "2": 1.0}}  # schema 1: keyed by text, in text order
    assert [r["seed"] for r in pass_rates(old)] == [1, 2, 10]
    assert by_seed(old) == "1: 0.50, 2: 1.00, 10: 0.25"
    new = {"pass_rates": [{"seed": 10, "pass_rate": 0.25, "success": False},
                          {"seed": 2, "pass_rate": 1.0, "success": True}]}
    assert by_seed(new) == "2: 1.00, 10: 0.25"
    summary = {"seeds": [1, 2, 10], "rows": [{"key": "formative/x", "kind": "formative", "label": "x"} | old]}
    (tmp_path / "summary.json").write_text(json.dumps(summary))
    assert [r["seed"] for r in load(tmp_path).rows[0].summary["pass_rates"]] == [1, 2, 10]


def test_the_diagnosis_figures_refuse_an_unknown_diagnosis():
    from curricdsl.report import diagnosis_figures

    with pytest.raises(KeyError):
        diagnosis_figures.figure("astrology", [], {})
    assert set(diagnosis_figures.FIGURES) == set(diagnosis_figures.ALT)
    from curricdsl.diagnose import DIAGNOSES

    assert {d.name for d in DIAGNOSES} == set(diagnosis_figures.FIGURES)


def test_the_evidence_adds_up_to_the_kernels_fitness(evaluation_dir):
    """Each episode's rewards rule by rule (the per-rule kernels, the concurrent parts) sum to the fitness the
    rollout's own reward kernel gave it."""
    from curricdsl.evaluate.evidence import gather
    from curricdsl.evaluate.replay import Replay

    summary = json.loads((evaluation_dir / "summary.json").read_text())
    gathered = gather(Replay(evaluation_dir), summary["rows"])
    checked = 0
    for row in gathered.rows:
        if not row.rules:
            continue
        for run in row.runs:
            fitness = gathered.episodes[(row.key, run.seed)]["fitness"]
            assert np.allclose(run.rule_total.sum(axis=1), fitness, rtol=1e-9, atol=1e-6), row.key
            checked += 1
    assert checked >= 5
