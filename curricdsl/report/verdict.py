"""The verdict at the top of the report: each row passed or not, with its interval (and the paper's rate beside
it when the curriculum reproduces one); the comparisons the summative asks for, with Fisher exact p-values;
and the faults the diagnoses found, each linked to its section."""

from __future__ import annotations

from curricdsl.evaluate.stats import fisher_exact
from curricdsl.report.document import Para, Table, literal
from curricdsl.report.load import Evaluation, Row
from curricdsl.report.paper import Paper
from curricdsl.report.tables import rate

ROW_PASSES = 0.5  # a row passes when at least this share of its evaluated runs succeed
SIGNIFICANT = 0.05
# the pairs of summative variants compared: the composed skills against each rival, and the paper's claim that
# concurrent learning beats the baseline
PAIRS = (("hierarchy", "concurrent"), ("hierarchy", "baseline"), ("hierarchy", "expert"), ("concurrent", "baseline"))


def finding_anchor(name: str, row_key: str) -> str:
    return f"diagnosis-{name}-{row_key.replace('/', '-')}"


def passed(row: dict) -> bool | None:
    if not row.get("evaluated_runs"):
        return None
    return row["successful_runs"] >= ROW_PASSES * row["evaluated_runs"]


def rows_table(evaluation: Evaluation, paper: Paper | None) -> Table:
    header = ("row", "verdict", "success rate [95% CI]")
    if paper is not None:
        header += (f"paper ({literal(paper.title)})", "the paper's rate within our interval")
    body, classes = [], []
    for row in evaluation.rows:
        s, ok = row.summary, passed(row.summary)
        lo, hi = s.get("ci95") or (0.0, 1.0)
        cells = (f"[{s['label']}](#{row.anchor})", {True: "passed", False: "failed", None: "not evaluated"}[ok],
                 "-" if ok is None else f"{rate(s['success_rate'])} ({s['successful_runs']}/{s['evaluated_runs']}) "
                 f"[{rate(lo)}, {rate(hi)}]")
        if paper is not None:
            theirs = paper.rate(row)
            inside = "-" if theirs is None or ok is None else ("yes" if lo <= theirs <= hi else "no")
            cells += (rate(theirs) if theirs is not None else "not given", inside)
        body.append(cells)
        classes.append({True: "pass", False: "fail", None: ""}[ok])
    return Table(header, tuple(body), f"A row passes when at least {ROW_PASSES:.0%} of its evaluated runs succeed "
                 "(a run succeeds when its best network passes its assessment on the required share of held-out "
                 "episodes); 95% Wilson interval.", classes=tuple(classes))


def pairs(evaluation: Evaluation) -> list[tuple[Row, Row]]:
    """The comparisons asked for: summative variant against variant (PAIRS), each revision against its original."""
    on = {}  # each summative assessment's variants: the keys of those after the first end in @<assessment>
    for r in evaluation.rows:
        if r.kind != "formative":
            on.setdefault(r.summary.get("key", "").partition("@")[2], {})[r.kind] = r
    out = [(kinds[a], kinds[b]) for kinds in on.values() for a, b in PAIRS if a in kinds and b in kinds]
    return out + [(revision, original) for original, revision in evaluation.revision_pairs()]


def comparisons(evaluation: Evaluation) -> Table | None:
    body = []
    for a, b in pairs(evaluation):
        x, y = a.summary, b.summary
        if not x.get("evaluated_runs") or not y.get("evaluated_runs"):
            continue
        p = fisher_exact(x["successful_runs"], x["evaluated_runs"], y["successful_runs"], y["evaluated_runs"])
        reading = ("differ at the 5% level" if p < SIGNIFICANT else
                   f"no significant difference with {x['evaluated_runs']} and {y['evaluated_runs']} runs")
        body.append((f"{x['label']} against {y['label']}",
                     f"{x['successful_runs']}/{x['evaluated_runs']} against {y['successful_runs']}/{y['evaluated_runs']}",
                     f"{p:.3g}", reading))
    if not body:
        return None
    return Table(("comparison", "successful runs", "p", "reading"), tuple(body),
                 "Successful runs of each pair, with the two-sided p-value of Fisher's exact test (the chance of "
                 "a difference at least this large between equal rates).", numeric=(2,))


def findings_table(evaluation: Evaluation, findings) -> Table | None:
    from curricdsl.diagnose import BY_NAME

    labels = {r.key: r.label for r in evaluation.rows}
    body = tuple((f"[{BY_NAME[f.name].title}](#{finding_anchor(f.name, f.row)})", labels.get(f.row, f.row), f.finding)
                 for f in findings if f.fault)
    if not body:
        return None
    return Table(("diagnosis", "row", "what was found"), body, "The faults the diagnoses found (of the formative "
                 "rows and the hierarchy); each links to its evidence and the revision it suggests.")


def blocks(evaluation: Evaluation, findings, paper: Paper | None, replay_error: str = "") -> list:
    rows = [passed(r.summary) for r in evaluation.rows]
    faults = [f for f in findings if f.fault]
    summary = (f"{rows.count(True)} of {len(rows)} rows passed"
               + (f", {rows.count(None)} not evaluated" if None in rows else "")
               + f"; the diagnoses found {len(faults)} fault{'s' * (len(faults) != 1)} in "
               f"{len({f.row for f in faults})} row{'s' * (len({f.row for f in faults}) != 1)}.")
    if paper is not None:
        summary += f" The curriculum reproduces {literal(paper.title)}: its rates stand beside ours."
    out = [Para(summary), rows_table(evaluation, paper)]
    table = comparisons(evaluation)
    if table is not None:
        out.append(table)
    if replay_error:
        out.append(Para(f"No diagnoses: {replay_error}."))
    else:
        out.append(findings_table(evaluation, findings) or Para("The diagnoses found no fault."))
    return out
