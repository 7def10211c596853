"""`curricc report`: the HTML page and the Markdown twin built from a smoke evaluation's run store alone."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest

from curricdsl.report import figures as F
from curricdsl.report import maps as M
from curricdsl.report.build import report
from curricdsl.report.code import function
from curricdsl.report.load import load

PNG = b"\x89PNG\r\n\x1a\n"


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


class Page(HTMLParser):
    """Table rows (as lists of cell texts), image sources and links of an HTML page."""

    def __init__(self):
        super().__init__()
        self.rows, self.images, self.links = [], [], []
        self._row, self._cell = None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "tr":
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []
        elif tag == "img":
            self.images.append(attrs.get("src", ""))
        elif tag in ("a", "link", "script"):
            self.links.append(attrs.get("href") or attrs.get("src") or "")

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.rows.append(self._row)
            self._row = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def built(smoke_evaluation, tmp_path_factory):
    """A copy of the smoke evaluation and its report (the shared evaluation directory stays untouched)."""
    source, _ = smoke_evaluation
    out = tmp_path_factory.mktemp("report") / "evaluation"
    shutil.copytree(source, out)
    written = report(out, workers=2)  # the rows side by side, whatever the machine's cores
    page = Page()
    page.feed(written.html.read_text(encoding="utf-8"))
    return out, written, page, json.loads((out / "summary.json").read_text())


def _image(data: bytes):
    from PIL import Image

    return Image.open(io.BytesIO(data))


def _nontrivial_png(data: bytes) -> None:
    assert data.startswith(PNG)
    im = _image(data).convert("RGB")
    assert im.width >= 200 and im.height >= 150
    pixels = np.asarray(im, dtype=np.int64)
    assert pixels.std() > 5, "a blank figure"
    packed = (pixels[..., 0] << 16) | (pixels[..., 1] << 8) | pixels[..., 2]
    assert len(np.unique(packed)) > 20, "a figure of a few flat colours"


def test_the_html_holds_the_results_of_every_row_of_summary_json(built):
    _, _, page, summary = built
    for row in summary["rows"]:
        matches = [r for r in page.rows if r and r[0] == row["label"] and len(r) == 8]
        assert matches, f"no results row for {row['label']}"
        cells = matches[0]
        assert cells[1] == row["assessment"]
        assert cells[2].startswith(f"{row['evaluated_runs']}/{row['runs']}")
        assert f"({row['successful_runs']}/{row['evaluated_runs']})" in cells[6]
        lo, hi = row["ci95"]
        assert f"[{100 * lo:.0f}%, {100 * hi:.0f}%]" in cells[6]
        if row["fitness"] is None:
            assert cells[3:6] == ["-", "-", "-"]
        else:
            assert cells[3] == f"{row['fitness']['min']:,.1f}"
            spread = f" ± {row['fitness']['sd']:,.1f}" if row["evaluated_runs"] > 1 else ""  # none for one run
            assert cells[4] == f"{row['fitness']['mean']:,.1f}{spread}"
            assert cells[5] == f"{row['fitness']['max']:,.1f}"
        assert cells[7] == ", ".join(f"{r['seed']}: {r['pass_rate']:.2f}" for r in row["pass_rates"])


def test_the_html_is_self_contained_and_every_figure_is_a_real_png(built):
    _, _, page, _ = built
    assert all(link.startswith("#") for link in page.links), page.links
    pngs = [s for s in page.images if s.startswith("data:image/png;base64,")]
    gifs = [s for s in page.images if s.startswith("data:image/gif;base64,")]
    assert len(pngs) + len(gifs) == len(page.images), "an image that is not embedded"
    assert len(pngs) >= 20
    for src in pngs:
        _nontrivial_png(base64.b64decode(src.split(",", 1)[1]))
    assert gifs, "no animation"
    for src in gifs:
        gif = _image(base64.b64decode(src.split(",", 1)[1]))
        assert gif.format == "GIF" and gif.n_frames > 5


def test_the_markdown_twin_links_files_that_exist(built):
    out, written, _, summary = built
    text = written.markdown.read_text(encoding="utf-8")
    assert written.markdown == out / "report" / "report.md"
    links = re.findall(r"\]\(([^)#]+)\)", text)
    assert any(name.endswith(".gif") for name in links)
    for name in links:
        data = (out / "report" / name).read_bytes()
        if name.endswith(".png"):
            _nontrivial_png(data)
    assert "| row | assessment | runs | min | mean ± sd | max |" in text
    for row in summary["rows"]:
        assert f"| {row['label']} | {row['assessment']} |" in text
    assert not [p for p in (out / "report").iterdir() if p.name.endswith(".tmp")]


def test_each_section_of_the_report_is_there(built):
    out, written, _, _ = built
    html = written.html.read_text(encoding="utf-8")
    evaluation = load(out)
    for name in ("Verdict", "Results", "Diagnoses (formative evaluation)", "Revisions beside their originals",
                 "Settings", "The compiled reward code", "Versions, seeds and hashes"):
        assert name in html
    pairs = evaluation.revision_pairs()
    assert pairs, "the shipped curriculum has revisions"
    for original, revision in pairs:
        assert f"{revision.instruction} beside {original.instruction}" in html
    for row in evaluation.rows:
        att = row.first.attribution
        if att is not None:
            for label in att["label"]:
                assert f"<td>{label}</td>" in html
            assert f"def reward_{row.instruction}(" in html
    assert (evaluation.summary["curriculum"]["hash"] + " (matches)") in html


def test_the_settings_tables_come_from_the_settings_models(built):
    from curricdsl.learn.problem import TrainSettings
    from sim.settings import describe_fields

    _, _, page, _ = built
    rows = {tuple(r[:2]) for r in page.rows if len(r) == 4}
    for name, f in TrainSettings.model_fields.items():
        assert (name, f.description) in rows
    for name, _, description in describe_fields():
        assert (name, description) in rows
    population = next(r for r in page.rows if len(r) == 4 and r[0] == "population")
    assert population[3] == "8"  # the smoke preset's, from settings.json


def test_missing_and_failed_runs_are_shown_not_fatal(built, tmp_path, cli):
    source, _, _, _ = built
    out = tmp_path / "broken"
    shutil.copytree(source, out, ignore=shutil.ignore_patterns("report"))
    shutil.rmtree(out / "formative" / "drive" / "seed-1")
    (out / "formative" / "collect" / "seed-1" / "generations.npz").unlink()
    (out / "formative" / "collect" / "seed-1" / "front.npz").write_bytes(b"torn")
    shutil.rmtree(out / "summative" / "hierarchy")
    failed = out / "formative" / "drive_quiet" / "seed-1"
    (failed / "failed.json").write_text(json.dumps({"job": "x", "error": "ValueError: boom"}))
    summary = json.loads((out / "summary.json").read_text())
    summary["rows"][3]["failed"] = [{"seed": 1, "job": "x", "error": "ValueError: boom"}]
    (out / "summary.json").write_text(json.dumps(summary))
    result = cli("report", str(out), "--no-animation", "-q")
    assert result.returncode == 0, result.stderr
    html = (out / "report" / "report.html").read_text(encoding="utf-8")
    assert "missing: trajectories of the recorded generations: no generations.npz" in html
    assert "missing: fitness curves: no history.jsonl in any run of this row" in html
    assert "unreadable front.npz" in html
    assert "ValueError: boom" in html
    assert html.count('class="missing"') >= 4
    assert (out / "report" / "report.md").exists()


def test_the_same_evaluation_gives_the_same_report_bytes(built, tmp_path):
    # built here with the rows spread over forked workers; again in another process, on one worker and with
    # another string hashing (a set's order must not reach the page)
    out, written, _, _ = built
    again = tmp_path / "again.html"
    code = (f"from pathlib import Path; from curricdsl.report.build import report; "
            f"report(Path({str(out)!r}), Path({str(again)!r}), workers=1)")
    done = subprocess.run([sys.executable, "-c", code], env=os.environ | {"PYTHONHASHSEED": "0"},
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert again.read_bytes() == written.html.read_bytes()


def test_workers_below_one_is_a_usage_error(tmp_path, cli):
    result = cli("report", str(tmp_path), "--workers", "0")
    assert result.returncode == 2
    assert "--workers must be >= 1, got 0" in result.stderr


def test_not_an_evaluation_directory_exits_2_with_one_line(tmp_path, cli):
    result = cli("report", str(tmp_path))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "not an evaluation directory" in result.stderr


# ---------------------------------------------------------------- figures and helpers on small data


def _history(values):
    return [{"generation": g, "fitness_max": v, "fitness_mean": v / 2, "fitness_min": -v} for g, v in
            enumerate(values)]


def test_fitness_curves_take_runs_of_unequal_length():
    gens, matrix = F.history_matrix([_history([1, 2, 3]), _history([4, 5])], "fitness_max")
    assert list(gens) == [0, 1, 2]
    assert np.isnan(matrix[1, 2]) and matrix[0, 2] == 3
    _nontrivial_png(F.png(F.fitness_curves("x", [_history([1, 2, 3]), _history([4, 5]), []])))
    assert F.fitness_curves("x", [[], []]) is None


def test_footprint_counts_only_the_valid_steps_of_each_episode():
    shepherd = np.full((2, 5, 2), np.nan)
    shepherd[0, :3] = [[0, 0], [1, 1], [2, 2]]
    shepherd[1, :2] = [[5, 5], [6, 6]]
    pts = M.valid_positions(shepherd, np.array([2, 1]))
    assert pts.shape == (5, 2)
    assert M.footprint("x", [None], "gcm", None) is None


def test_attribution_switches_to_symlog_only_when_one_rule_dwarfs_the_rest():
    assert F.symlog_threshold(np.array([10.0, -8.0, 3.0])) is None
    assert F.symlog_threshold(np.array([8000.0, -300.0, 3.0])) == 300.0
    att = {"per_rule": np.array([[1.0, -2.0], [0.5, 0.0]]), "index": np.array([1, 2]), "line": np.array([7, 9]),
           "label": np.array(["near", "far"]), "text": np.array(["near: award 1", "far: punish 2"])}
    _nontrivial_png(F.png(F.attribution("x", att)))
    assert F.attribution("x", None) is None


def test_a_function_is_cut_from_the_generated_module():
    code = "X = 1\n\n\n# a rule\n@njit\ndef reward_a(prev, cur):\n    total = 0.0\n\n    return total\n\n\n" \
           "@njit\ndef reward_b(prev, cur):\n    return 1.0\n"
    assert function(code, "reward_a") == "# a rule\n@njit\ndef reward_a(prev, cur):\n    total = 0.0\n\n" \
                                          "    return total\n"
    assert function(code, "reward_b").endswith("return 1.0\n")
    assert function(code, "reward_c") is None


def test_load_refuses_a_directory_without_summary(tmp_path):
    from curricdsl.errors import UsageError

    with pytest.raises(UsageError):
        load(tmp_path)
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(UsageError):
        load(tmp_path)


def test_a_revision_is_set_beside_the_line_of_its_original_on_the_same_task():
    from types import SimpleNamespace

    from curricdsl.report.load import Evaluation, Row

    def row(key, instruction, assessment, revises="", after="", skill="driving"):
        return Row({"key": key, "kind": "formative", "instruction": instruction, "skill": skill,
                    "assessment": assessment, "revises": revises, "after": after}, [])

    # the chain's stage of the original comes first in the plan: matched by instruction alone, it was paired
    stage = row("formative/drive_around", "drive", "drive_around_env", after="formative/drive")
    plain = row("formative/drive", "drive", "drive_env")
    quiet = row("formative/drive_quiet", "drive_quiet", "drive_env", revises="drive")
    elsewhere = row("formative/quiet_around", "drive_quiet", "far_env", revises="drive")
    pairs = Evaluation.revision_pairs(SimpleNamespace(rows=[stage, plain, quiet, elsewhere]))
    assert [(o.key, r.key) for o, r in pairs] == [("formative/drive", "formative/drive_quiet")]
