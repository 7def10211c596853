"""A report written again into the same DIR/report: it replaces the earlier one's files, and removes the
figures the earlier one wrote that it no longer draws (so nothing beside report.md is another report's)."""

from __future__ import annotations

import pytest

from curricdsl.report import build, sections
from curricdsl.report.document import Animation, Document, Image


def document(animate: bool) -> Document:
    doc = Document("Evaluation of odd")
    still = Image("formative-drive-generations.png", b"\x89PNG still", "still")
    doc.add(Image("overview.png", b"\x89PNG overview", "overview"))
    doc.add(Animation("formative-drive-generations.gif", b"GIF89a", still, "animation") if animate else still)
    return doc


@pytest.fixture
def evaluation(tmp_path, monkeypatch):
    (tmp_path / "summary.json").write_text('{"rows": []}\n')
    monkeypatch.setattr(sections, "build", lambda evaluation, log, animate, workers: document(animate))
    return tmp_path


def test_a_report_without_animation_after_one_with_removes_the_gif(evaluation):
    first = build.report(evaluation)
    assert (evaluation / "report" / "formative-drive-generations.gif").is_file() and len(first.files) == 3
    second = build.report(evaluation, animate=False)
    assert sorted(p.name for p in (evaluation / "report").iterdir()) == [
        "formative-drive-generations.png", "overview.png", "report.html", "report.md"]
    assert len(second.files) == 2


def test_other_files_in_the_report_directory_are_kept(evaluation):
    (evaluation / "report").mkdir()
    for name in ("notes.txt", "page.html"):
        (evaluation / "report" / name).write_text("mine\n")
    build.report(evaluation, animate=False)
    assert (evaluation / "report" / "notes.txt").read_text() == "mine\n"
    assert (evaluation / "report" / "page.html").read_text() == "mine\n"
