"""The plan of an evaluation: which rows a curriculum asks for, and the jobs (runs) that fill them.

Rows: one per formative line (a skill trained alone with an instruction or a revision on its assessment),
and the summative variants: the hierarchy (the formatively trained skill networks switched by the selector),
the concurrent network (one network on the summed instructions), the baseline and the expert. Every
trained row has R runs with seeds seed0, seed0 + 1, ...; the summative evaluation of seed s uses the runs of
seed s, on held-out episodes no training run saw.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path


@dataclass(frozen=True)
class Row:
    """One line of the results table."""

    key: str  # directory under the evaluation dir, e.g. formative/drive or summative/concurrent
    kind: str  # formative | hierarchy | concurrent | baseline | expert
    label: str
    skill: str
    instruction: str  # instruction or revision name; "concurrent" for the summed reward; "" when untrained
    assessment: str
    trained: bool
    revises: str = ""  # for a revision row: the instruction it revises


@dataclass(frozen=True)
class Job:
    """One unit of work for a process of the pool."""

    kind: str  # train | summative
    curriculum: str
    out: str  # evaluation directory
    seed: int
    row: Row | None = None
    overrides: tuple[tuple[str, int], ...] = ()
    held_out: int | None = None
    record: bool = False  # keep trajectories of the recorded generations and reward attribution (first run)
    reuse: tuple[str, ...] = ()  # evaluation directories whose runs may stand in, matched by fingerprint

    @property
    def name(self) -> str:
        what = self.row.key if self.row is not None else "summative"
        return f"{what} seed {self.seed}"

    def as_dict(self) -> dict:
        return asdict(self)


def _revision_bases(compiled) -> dict[str, str]:
    return {r.name: r.base for r in compiled.curriculum.revisions}


def rows(compiled, formative: bool = True, summative: bool = True) -> list[Row]:
    out: list[Row] = []
    bases = _revision_bases(compiled)
    if formative:
        for skill, instruction, assessment in compiled.formative:
            base = bases.get(instruction, "")
            label = f"{skill.split('.')[-1]} ({instruction}{', revises ' + base if base else ''})"
            out.append(Row(f"formative/{instruction}", "formative", label, skill, instruction, assessment, True, base))
    spec = compiled.summative
    if summative and spec is not None:
        a = spec.assessment
        if spec.hierarchy_skills:
            out.append(Row("summative/hierarchy", "hierarchy", "hierarchy (" + ", ".join(
                s.split(".")[-1] for s in spec.hierarchy_skills) + ")", "", "", a, False))
        if spec.concurrent:
            how = spec.concurrent_switch or " + ".join(spec.concurrent)
            out.append(Row("summative/concurrent", "concurrent", f"concurrent ({how})",
                           "", "concurrent", spec.concurrent_assessment or a, True))
        if spec.baseline:
            out.append(Row("summative/baseline", "baseline", f"baseline ({spec.baseline})", "", spec.baseline,
                           spec.baseline_assessment or a, True))
        if spec.expert:
            out.append(Row("summative/expert", "expert", "expert (Strömbom)", "", "", a, False))
    return out


def hierarchy_rows(compiled, all_rows: list[Row]) -> list[Row]:
    """The formative row whose networks act for each hierarchy skill: the first line training that skill."""
    chosen = []
    for skill in compiled.summative.hierarchy_skills:
        row = next((r for r in all_rows if r.kind == "formative" and r.skill == skill), None)
        if row is None:
            raise ValueError(f"the hierarchy uses skill {skill!r}, which no formative line trains")
        chosen.append(row)
    return chosen


def jobs(compiled, path: Path, out: Path, seeds: list[int], overrides: dict, held_out: int | None,
         formative: bool = True, summative: bool = True,
         reuse: tuple[str, ...] = ()) -> tuple[list[Row], list[Job], list[Job]]:
    """(rows, training jobs, summative jobs). Summative needs the formative rows of the hierarchy too."""
    all_rows = rows(compiled, formative=True, summative=summative)
    shown = [r for r in all_rows if formative or r.kind != "formative" or _in_hierarchy(compiled, r, summative)]
    items = tuple(sorted(overrides.items()))
    # seed by seed, so that an evaluation cut short holds whole seeds: every row with the same number of runs
    train = [Job("train", str(path), str(out), s, row=r, overrides=items, held_out=held_out, record=(k == 0),
                 reuse=tuple(reuse)) for k, s in enumerate(seeds) for r in shown if r.trained]
    final = [Job("summative", str(path), str(out), s, held_out=held_out) for s in seeds] if summative and \
        compiled.summative is not None else []
    return shown, train, final


def _in_hierarchy(compiled, row: Row, summative: bool) -> bool:
    if not summative or compiled.summative is None:
        return False
    return row in hierarchy_rows(compiled, rows(compiled, summative=False))
