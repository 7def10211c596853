"""The report's diagnoses (Dick and Carey's step 8): an overview of every check on every row, then one section
per diagnosis with its threshold, its figure, and each fault's evidence and suggested revision."""

from __future__ import annotations

from curricdsl.diagnose import BY_NAME, DIAGNOSES
from curricdsl.report import diagnosis_figures
from curricdsl.report.document import Heading, Image, Missing, Para, Table
from curricdsl.report.figures import png
from curricdsl.report.load import Evaluation, Row
from curricdsl.report.verdict import finding_anchor


def cell(f) -> str:
    """A finding in a table cell: its verdict and value, linked to its evidence when at fault."""
    shown = f"{f.verdict} ({BY_NAME[f.name].show(f.value)})"
    return f"[{shown}](#{finding_anchor(f.name, f.row)})" if f.fault else shown


def overview(evaluation: Evaluation, findings) -> Table:
    by = {(f.name, f.row): f for f in findings}
    used = [d for d in DIAGNOSES if any(f.name == d.name for f in findings)]
    body, classes = [], []
    for row in evaluation.rows:
        cells = tuple(cell(by[(d.name, row.key)]) if (d.name, row.key) in by else "-" for d in used)
        body.append((row.label, *cells))
        classes.append("fault" if any(by.get((d.name, row.key)) and by[(d.name, row.key)].fault for d in used) else "")
    return Table(("row", *(f"[{d.title}](#diagnosis-{d.name})" for d in used)), tuple(body),
                 "Every diagnosis on every row it applies to: fault or ok, and the value it measured (-: does not "
                 "apply).", classes=tuple(classes))


def section(evaluation: Evaluation, findings, replay_error: str = "") -> list:
    out = [Heading(2, "Diagnoses (formative evaluation)", "diagnoses"),
           Para("Dick and Carey's step 8 finds an instruction's weaknesses so that step 9 can revise them. Each "
                "diagnosis below is a named check with its threshold, run on every row it applies to, from every "
                "run's held-out episodes replayed from its best network and seeds; a fault shows its evidence and "
                "the revision it suggests.")]
    if replay_error:
        return out + [Missing(f"diagnoses: {replay_error}")]
    out.append(overview(evaluation, findings))
    labels = {r.key: r.label for r in evaluation.rows}
    for d in DIAGNOSES:
        mine = [f for f in findings if f.name == d.name]
        if not mine:
            continue
        out += [Heading(3, d.title, f"diagnosis-{d.name}"), Para(f"Measures the {d.measures}; a fault {d.fires}.")]
        out.append(Table(("row", "value", "verdict", "what was found"),
                         tuple((labels.get(f.row, f.row), d.show(f.value), f.verdict, f.finding) for f in mine),
                         classes=tuple("fault" if f.fault else "" for f in mine)))
        fig = diagnosis_figures.figure(d.name, mine, labels)
        if fig is not None:
            out.append(Image(f"diagnosis-{d.name}.png", png(fig), f"{d.title}, every row it was run on.",
                             diagnosis_figures.ALT[d.name]))
        for f in (f for f in mine if f.fault):
            out += fault(f, labels.get(f.row, f.row))
    return out


def fault(f, label: str) -> list:
    d = BY_NAME[f.name]
    out = [Heading(4, f"{label}: {d.title.lower()}", finding_anchor(f.name, f.row)),
           Para(f"Found: {f.finding} ({d.show(f.value)}; a fault {d.fires}).")]
    if f.evidence:
        out.append(Table(("evidence", "figure"), f.evidence))
    out.append(Para(f"Suggested revision: {f.revision}."))
    return out


def row_table(row: Row, findings) -> Table | None:
    """The diagnoses of one row, for its own section."""
    mine = [f for f in findings if f.row == row.key]
    if not mine:
        return None
    body = tuple((f"[{BY_NAME[f.name].title}](#diagnosis-{f.name})", BY_NAME[f.name].show(f.value),
                  BY_NAME[f.name].fires, cell(f)) for f in mine)
    return Table(("diagnosis", "value", "fault when", "verdict"), body, f"The diagnoses of {row.label}.",
                 classes=tuple("fault" if f.fault else "" for f in mine))
