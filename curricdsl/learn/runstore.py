"""The run store: one directory per training run, readable without the code that wrote it (docs/runs.md).

    curriculum.curric    the curriculum's source, as trained
    settings.json        resolved settings: strategy, world, assessment, network layout, hashes, versions
    history.jsonl        one JSON object per generation
    checkpoint.npz       PDE state and the Generator's state after the last finished generation
    best_networks.npz    the best network of each recorded generation, keys "gen_00000", ...; "final"
    front.npz            the final Pareto front: params (F, K), fitness (F,), hidden (F,)
    population.npz       the final population, params (P, K): what a later stage of a chain starts from
    run.json             the summary: status, generations done, final best fitness, held-out pass rate

Every file is written atomically, so an interrupted run leaves the last complete state behind.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

import numpy as np

from curricdsl.files import write_atomic

FILES = ("curriculum.curric", "settings.json", "history.jsonl", "checkpoint.npz", "best_networks.npz",
         "front.npz", "population.npz", "run.json")


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


class RunStore:
    """Reads and writes one run directory."""

    def __init__(self, path: Path):
        self.path = Path(path)

    def file(self, name: str) -> Path:
        return self.path / name

    def exists(self) -> bool:
        return self.file("run.json").exists()

    def differences(self, source_hash: str, strategy: dict) -> list[str]:
        """What differs between this run's curriculum and settings and the given ones ([] if nothing)."""
        if not self.file("settings.json").exists():
            return []
        old = self.read_json("settings.json")
        out = ["the curriculum text"] if old.get("source_hash") != source_hash else []
        old_strategy = old.get("strategy", {})
        out += [f"{k} ({old_strategy.get(k)!r} -> {v!r})" for k, v in sorted(strategy.items())
                if k in old_strategy and old_strategy[k] != v]
        return out

    def write_json(self, name: str, data) -> None:
        write_atomic(self.file(name), json.dumps(data, indent=2, sort_keys=True, default=_plain) + "\n")

    def read_json(self, name: str):
        return json.loads(self.file(name).read_text(encoding="utf-8"))

    def write_npz(self, name: str, arrays: dict[str, np.ndarray]) -> None:
        write_atomic(self.file(name), _npz_bytes(arrays))

    def read_npz(self, name: str) -> dict[str, np.ndarray]:
        with np.load(self.file(name)) as data:
            return {k: data[k] for k in data.files}

    def write_history(self, rows: list[dict]) -> None:
        """The whole history, rewritten atomically (at the start of a run, and when a resume truncates it)."""
        write_atomic(self.file("history.jsonl"), "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))

    def append_history(self, row: dict) -> None:
        """One generation's row at the end of the history: one line, flushed (a killed run leaves at most a
        torn last line, which read_history skips and a resume drops)."""
        with open(self.file("history.jsonl"), "a", encoding="utf-8") as f:
            f.write(json.dumps(row, sort_keys=True) + "\n")

    def sync_history(self) -> None:
        """Make the appended rows durable before a checkpoint that counts them commits."""
        path = self.file("history.jsonl")
        if path.exists():
            fd = os.open(path, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)

    def read_history(self) -> list[dict]:
        path = self.file("history.jsonl")
        if not path.exists():
            return []
        rows = []
        for line in path.read_text(encoding="utf-8").split("\n"):
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:  # a blank line, or the torn last line of a killed run
                if line.strip():
                    break
        return rows


def _plain(value):
    """JSON for numpy scalars and arrays."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} as JSON")
