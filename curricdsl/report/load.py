"""Read an evaluation directory (summary.json and its run stores) into plain records; a missing or broken file
becomes None and a note, never an exception."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from curricdsl.errors import UsageError
from curricdsl.evaluate.summary import pass_rates
from curricdsl.learn.runstore import DamagedRun, read_json_file, read_npz_file


@dataclass
class Run:
    """One seed of one row: a training run store, or only the held-out episodes of an untrained variant."""

    seed: int
    path: Path
    status: str  # finished | running | failed | missing | episodes (untrained variant)
    error: str = ""
    settings: dict | None = None
    info: dict | None = None  # run.json
    history: list[dict] = field(default_factory=list)
    front: dict | None = None
    episodes: dict | None = None
    generations: dict | None = None
    attribution: dict | None = None
    problems: list[str] = field(default_factory=list)  # files present but unreadable


@dataclass
class Row:
    """A line of summary.json and its runs, in seed order."""

    summary: dict
    runs: list[Run]

    @property
    def key(self) -> str:
        return self.summary["key"]

    @property
    def kind(self) -> str:
        return self.summary["kind"]

    @property
    def label(self) -> str:
        return self.summary["label"]

    @property
    def instruction(self) -> str:
        return self.summary.get("instruction", "")

    @property
    def variant(self) -> str:
        """A summative row's name in summative/seed-S.json (the key without `summative/`)."""
        return self.key.split("/", 1)[1]

    @property
    def anchor(self) -> str:
        return self.key.replace("/", "-").replace("@", "-at-")

    @property
    def trained(self) -> bool:
        return any(r.settings is not None or r.history for r in self.runs)

    @property
    def first(self) -> Run | None:
        return self.runs[0] if self.runs else None


@dataclass
class Evaluation:
    path: Path
    summary: dict
    plan: dict | None  # evaluation.json
    source: str | None  # DIR/curriculum.curric
    rows: list[Row]
    summative: dict[int, dict]  # seed -> summative/seed-<s>.json

    @property
    def seeds(self) -> list[int]:
        return [int(s) for s in self.summary.get("seeds", [])]

    def row(self, key: str) -> Row | None:
        return next((r for r in self.rows if r.key == key), None)

    def revision_pairs(self) -> list[tuple[Row, Row]]:
        """(original, revision) for every revision row whose original is a row too: the line of the revised
        instruction that teaches the same skill on the same assessment, from the same start (`after`) when
        there is one. Matched by instruction alone, a revision was set beside whichever line of the original
        came first in the plan, a chain's stage on another assessment if that came first."""
        out = []
        for row in self.rows:
            base = row.summary.get("revises")
            if not base:
                continue
            same_task = [r for r in self.rows if r.kind == row.kind and r.instruction == base
                         and all(r.summary.get(k) == row.summary.get(k) for k in ("skill", "assessment"))]
            original = next((r for r in same_task if r.summary.get("after") == row.summary.get("after")),
                            same_task[0] if same_task else None)
            if original is not None:
                out.append((original, row))
        return out


def _json(path: Path, problems: list[str]):
    if not path.exists():
        return None
    try:
        return read_json_file(path)
    except DamagedRun as err:
        problems.append(f"{path.name}: {err.problem}")
    except OSError as err:
        problems.append(f"{path.name}: {err}")
    return None


def _npz(path: Path, problems: list[str]) -> dict | None:
    if not path.exists():
        return None
    try:
        return read_npz_file(path)
    except DamagedRun as err:  # a torn or foreign file: shown as missing
        problems.append(f"{path.name}: {err.problem}")
    except Exception as err:
        problems.append(f"{path.name}: {type(err).__name__}: {err}")
    return None


def _history(path: Path, problems: list[str]) -> list[dict]:
    """The rows that read; each line that does not (not UTF-8, not JSON) is a problem."""
    if not path.exists():
        return []
    rows = []
    for number, line in enumerate(path.read_bytes().splitlines(), 1):
        if line.strip():
            try:
                rows.append(json.loads(line.decode("utf-8")))
            except ValueError:
                problems.append(f"history.jsonl: line {number} is not a JSON row (garbled or not UTF-8)")
    return rows


def load_run(path: Path, seed: int, trained: bool) -> Run:
    problems: list[str] = []
    failed = _json(path / "failed.json", problems)
    info = _json(path / "run.json", problems) if trained else None
    episodes = _npz(path / "episodes.npz", problems)
    if failed is not None:
        status = "failed"
    elif trained and info is not None:
        status = info.get("status", "running")
    elif not trained and episodes is not None:
        status = "episodes"
    else:
        status = "missing"
    run = Run(seed=seed, path=path, status=status, error=(failed or {}).get("error", ""), info=info,
              episodes=episodes, problems=problems)
    if trained:
        run.settings = _json(path / "settings.json", problems)
        run.history = _history(path / "history.jsonl", problems)
        run.front = _npz(path / "front.npz", problems)
        run.generations = _npz(path / "generations.npz", problems)
        run.attribution = _npz(path / "attribution.npz", problems)
    return run


def _trained(plan: dict | None, key: str, kind: str) -> bool:
    for planned in (plan or {}).get("rows_planned", []):
        if planned.get("key") == key:
            return bool(planned.get("trained"))
    return kind not in ("hierarchy", "expert")


def load(path: Path) -> Evaluation:
    """The evaluation in `path`; UsageError when it is not an evaluation directory."""
    path = Path(path)
    summary_path = path / "summary.json"
    if not summary_path.is_file():
        from curricdsl.evaluate.unfinished import is_unfinished, unfinished

        if is_unfinished(path):
            raise unfinished(path, "report")
        raise UsageError(f"{path} is not an evaluation directory (no summary.json; `curricc evaluate FILE "
                         "--out DIR` makes one)")
    try:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise UsageError(f"{summary_path} is not readable JSON: {err}") from None
    if not isinstance(summary, dict) or not isinstance(summary.get("rows"), list):
        raise UsageError(f"{summary_path} has no `rows`: not a summary written by `curricc evaluate`")
    problems: list[str] = []
    plan = _json(path / "evaluation.json", problems)
    source_path = path / "curriculum.curric"
    source = source_path.read_text(encoding="utf-8", errors="replace") if source_path.is_file() else None
    seeds = [int(s) for s in summary.get("seeds", [])]
    rows = []
    for number, entry in enumerate(summary["rows"], 1):
        if not isinstance(entry, dict):
            raise UsageError(f"{summary_path}: row {number} is not an object: not a summary of `curricc evaluate`")
        entry = {"key": f"row-{number}", "kind": "?", "assessment": "", "runs": 0, "evaluated_runs": 0,
                 "successful_runs": 0, "success_rate": None, "fitness": None, "pass_rates": []} | entry
        entry.setdefault("label", entry["key"])
        entry["pass_rates"] = pass_rates(entry)  # either schema, in seed order
        trained = _trained(plan, entry["key"], entry["kind"])
        runs = [load_run(path / entry["key"] / f"seed-{s}", s, trained) for s in seeds]
        rows.append(Row(entry, runs))
    summative = {}
    for s in seeds:
        data = _json(path / "summative" / f"seed-{s}.json", problems)
        if data is not None:
            summative[s] = data
    return Evaluation(path, summary, plan, source, rows, summative)
