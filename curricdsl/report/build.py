"""`report(DIR)`: read an evaluation directory, build the document once, write the HTML page and the Markdown
twin (DIR/report/report.md beside its figures), every file atomically."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from curricdsl.report import html, markdown, sections
from curricdsl.files import write_atomic
from curricdsl.report.load import load


@dataclass(frozen=True)
class Written:
    html: Path
    markdown: Path
    files: tuple[Path, ...]  # the figures beside report.md
    missing: int  # pieces shown as missing
    damaged: tuple[str, ...] = ()  # files of run stores that could not be read: path, what is wrong, the way out


def report(directory: Path, html_path: Path | None = None, log=lambda message: None, animate: bool = True,
           workers: int | None = None) -> Written:
    """Build the report of the evaluation in `directory`; UsageError when it is not one. Without `animate`,
    the recorded generations are a still figure only (faster). The rows' sections are built by `workers`
    processes (one per core by default, sections.build); the report is the same whatever their number."""
    from curricdsl.learn.runstore import way_out
    from curricdsl.report.document import Missing

    evaluation = load(Path(directory))
    doc = sections.build(evaluation, log, animate, workers)
    out_dir = Path(directory) / "report"
    html_path = Path(html_path) if html_path is not None else out_dir / "report.html"
    written = []
    for name, data in markdown.files(doc).items():
        write_atomic(out_dir / name, data)
        written.append(out_dir / name)
    md_path = out_dir / "report.md"
    write_atomic(md_path, markdown.render(doc))
    write_atomic(html_path, html.render(doc))
    _drop_stale_figures(out_dir, written)
    damaged = tuple(f"{run.path / problem}\n  hint: {way_out(run.path)}" for row in evaluation.rows
                    for run in row.runs for problem in run.problems)
    return Written(html_path, md_path, tuple(written), sum(isinstance(b, Missing) for b in doc.blocks), damaged)


def _drop_stale_figures(out_dir: Path, written: list[Path]) -> None:
    """Remove the figures of an earlier report that this one did not write (the GIFs of a report made with
    animation, then one with --no-animation; a row's figures that are now missing): left beside report.md, they
    were taken for this report's, and committed with it."""
    keep = {p.name for p in written}
    for stale in sorted(out_dir.glob("*")):
        if stale.suffix in (".png", ".gif") and stale.name not in keep and stale.is_file():
            stale.unlink()
