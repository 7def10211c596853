"""The plan of an evaluation: which rows a curriculum asks for, and the jobs (runs) that fill them.

Rows: one per formative line (a skill trained alone with an instruction or a revision on its assessment),
and the summative variants: the hierarchy (the formatively trained skill networks switched by the selector),
the concurrent network (one network on the summed instructions), the baseline and the expert, on each
summative assessment. Every trained row has R runs with seeds seed0, seed0 + 1, ...; the summative evaluation
of seed s uses the runs of seed s, on held-out episodes no training run saw.

A row may need other rows' runs of the same seed: a stage of a chain (a line `after` another) starts from its
predecessor's final population, and a line on a hand-over assessment starts where the hierarchy's other skills
hand over. Training jobs come in waves (Job.wave): a job runs once every row it needs has finished its wave.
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
    after: str = ""  # for a stage of a chain: the key of the row whose final population it starts from
    needs: tuple[str, ...] = ()  # keys of the rows whose runs of the same seed must be finished first

    @property
    def variant(self) -> str:
        """A summative row's name in summative/seed-S.json: its key without `summative/`."""
        return self.key.split("/", 1)[1]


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
    wave: int = 0  # jobs of wave w run after every job of the waves before: what they need is finished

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
        out += _formative_rows(compiled, bases)
    spec = compiled.summative
    if summative and spec is not None:
        for k, a in enumerate(spec.assessments):
            out += _summative_rows(spec, a, "" if k == 0 else f"@{a}")
    return out


def _formative_rows(compiled, bases: dict[str, str]) -> list[Row]:
    """One row per formative line, keyed by its name (the instruction's unless the line names itself); it needs
    the rows of the lines the compiler says must be trained first (the stage before, the skills that hand over)."""
    out = []
    for line in compiled.formative_lines:
        base = bases.get(line.instruction, "")
        named = f"{line.name}: " if line.name != line.instruction else ""
        label = f"{line.skill.split('.')[-1]} ({named}{line.instruction}{', revises ' + base if base else ''}" + \
            (f", after {line.after}" if line.after else "") + ")"
        after = f"formative/{line.after}" if line.after else ""
        needs = tuple(f"formative/{n}" for n in compiled.needs.get(line.name, ()))
        out.append(Row(f"formative/{line.name}", "formative", label, line.skill, line.instruction, line.assessment,
                       True, base, after, needs))
    return out


def _summative_rows(spec, a: str, suffix: str) -> list[Row]:
    """The summative variants on assessment `a`; those of the first assessment keep their plain keys, the others
    end in @<assessment> and evaluate the same networks (the trained variants train once, on their own)."""
    on = f" on {a}" if suffix else ""
    out = []
    if spec.hierarchy_skills:
        out.append(Row(f"summative/hierarchy{suffix}", "hierarchy", "hierarchy (" + ", ".join(
            s.split(".")[-1] for s in spec.hierarchy_skills) + ")" + on, "", "", a, False))
    if spec.concurrent:
        how = spec.concurrent_switch or " + ".join(spec.concurrent)
        out.append(Row(f"summative/concurrent{suffix}", "concurrent", f"concurrent ({how}){on}", "", "concurrent",
                       a if suffix else spec.concurrent_assessment or a, not suffix))
    if spec.baseline:
        out.append(Row(f"summative/baseline{suffix}", "baseline", f"baseline ({spec.baseline}){on}", "",
                       spec.baseline, a if suffix else spec.baseline_assessment or a, not suffix))
    if spec.expert:
        out.append(Row(f"summative/expert{suffix}", "expert", f"expert (Strömbom){on}", "", "", a, False))
    return out


def hierarchy_rows(compiled, all_rows: list[Row]) -> list[Row]:
    """The formative row whose networks act for each hierarchy skill: the last stage of the chain that starts at
    the first line training the skill (compiled.hierarchy_line)."""
    by_key = {r.key: r for r in all_rows}
    chosen = []
    for skill in compiled.summative.hierarchy_skills:
        row = by_key.get(f"formative/{compiled.hierarchy_line(skill)}")
        if row is None:
            raise ValueError(f"the hierarchy uses skill {skill!r}, which no formative line trains")
        chosen.append(row)
    return chosen


def waves(all_rows: list[Row]) -> dict[str, int]:
    """Each trained row's wave: 0 when it needs nothing, else one more than the latest row it needs."""
    by_key = {r.key: r for r in all_rows}
    wave: dict[str, int] = {}

    def depth(key: str, path: tuple[str, ...]) -> int:
        if key in path:
            raise ValueError("formative lines need each other in a circle: " + " -> ".join(path + (key,)))
        if key not in wave:
            needs = by_key[key].needs if key in by_key else ()
            wave[key] = max((depth(k, path + (key,)) + 1 for k in needs), default=0)
        return wave[key]

    for r in all_rows:
        if r.trained:
            depth(r.key, ())
    return wave


def jobs(compiled, path: Path, out: Path, seeds: list[int], overrides: dict, held_out: int | None,
         formative: bool = True, summative: bool = True,
         reuse: tuple[str, ...] = ()) -> tuple[list[Row], list[Job], list[Job]]:
    """(rows, training jobs, summative jobs). Summative needs the formative rows of the hierarchy too."""
    all_rows = rows(compiled, formative=True, summative=summative)
    shown = [r for r in all_rows if formative or r.kind != "formative" or _needed(compiled, r, summative)]
    items = tuple(sorted(overrides.items()))
    depth = waves(all_rows)
    # wave by wave, and seed by seed within a wave, so that an evaluation cut short holds whole seeds
    train = [Job("train", str(path), str(out), s, row=r, overrides=items, held_out=held_out, record=(k == 0),
                 reuse=tuple(reuse), wave=depth[r.key])
             for w in sorted(set(depth.values())) for k, s in enumerate(seeds) for r in shown
             if r.trained and depth[r.key] == w]
    final = [Job("summative", str(path), str(out), s, held_out=held_out) for s in seeds] if summative and \
        compiled.summative is not None else []
    return shown, train, final


def _needed(compiled, row: Row, summative: bool) -> bool:
    """A formative row the summative needs: a hierarchy skill's, or one such a row needs (a chain's stages, the
    skills that hand over to it)."""
    if not summative or compiled.summative is None:
        return False
    formative = rows(compiled, summative=False)
    by_key, todo, needed = {r.key: r for r in formative}, [r.key for r in hierarchy_rows(compiled, formative)], set()
    while todo:
        key = todo.pop()
        if key not in needed:
            needed.add(key)
            todo.extend(by_key[key].needs)
    return row.key in needed
