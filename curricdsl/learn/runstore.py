"""The run store: one directory per training run, readable without the code that wrote it (docs/runs.md).

    curriculum.curric    the curriculum's source, as trained
    settings.json        resolved settings: strategy, world, assessment, network layout, hashes, versions
    history.jsonl        one JSON object per generation
    checkpoint.npz       PDE state and the Generator's state after the last finished generation
    best_networks.npz    the best network of each recorded generation, keys "gen_00000", ...; "final"
    front.npz            the final Pareto front: params (F, K), fitness (F,), hidden (F,)
    population.npz       the final population, params (P, K): what a later stage of a chain starts from
    run.json             the summary: status, generations done, final best fitness, held-out pass rate

Every file is written atomically, so an interrupted run leaves the last complete state behind. A file that
is missing, truncated or garbled all the same (a full disk, a copy cut short, a hand edit) is read as a
DamagedRun: which file, what is wrong with it, and how to train that run again.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from pathlib import Path

import numpy as np

from curricdsl.errors import UsageError
from curricdsl.files import write_atomic

FILES = ("curriculum.curric", "settings.json", "history.jsonl", "checkpoint.npz", "best_networks.npz",
         "front.npz", "population.npz", "run.json")


def _npz_bytes(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


class DamagedRun(UsageError):
    """A file of a run store that cannot be used: `path`, what is wrong with it (`problem`), and the way out."""

    def __init__(self, path: Path, problem: str, hint: str | None = None):
        super().__init__(f"{path}: {problem}", hint or way_out(Path(path).parent))
        self.path, self.problem = Path(path), problem


def way_out(run: Path) -> str:
    """How to train a damaged run again: delete its directory and run the command that made it."""
    evaluation = run.parent.parent.parent
    if (evaluation / "evaluation.json").exists():
        return (f"delete {run} and run the same `curricc evaluate ... --out {evaluation}` again: only that run "
                "is trained again")
    return f"delete {run} and run the same `curricc train ... --resume` again: only that run is trained again"


def _text(path: Path, hint: str | None = None) -> str:
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise DamagedRun(path, "missing", hint) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise DamagedRun(path, f"not UTF-8 text (byte 0x{data[err.start]:02x} at offset {err.start}): "
                         "garbled", hint) from None


def _json_problem(err: json.JSONDecodeError) -> str:
    if not err.doc.strip():
        return "empty"
    if err.pos >= len(err.doc.rstrip()) or err.msg.startswith("Unterminated string"):
        return "truncated (the JSON ends early)"
    return f"not JSON ({err.msg}, line {err.lineno} column {err.colno})"


def read_json_file(path: Path, hint: str | None = None):
    """The JSON in `path`; DamagedRun when it is missing, not UTF-8 or not JSON."""
    text = _text(path, hint)
    try:
        return json.loads(text)
    except json.JSONDecodeError as err:
        raise DamagedRun(path, _json_problem(err), hint) from None


def read_npz_file(path: Path, hint: str | None = None) -> dict[str, np.ndarray]:
    """Every array of the .npz in `path`, read whole (so a bad checksum shows here); DamagedRun when it is
    missing, truncated or not an npz archive."""
    try:
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise DamagedRun(path, "missing", hint) from None
    except (zipfile.BadZipFile, EOFError) as err:
        problem = "damaged (a checksum fails)" if "CRC" in str(err) else "truncated or not an npz archive"
        raise DamagedRun(path, f"{problem}: {err}", hint) from None
    except ValueError as err:  # numpy's words for a file that is no array archive (as pickled data)
        raise DamagedRun(path, f"not an npz archive: {err}", hint) from None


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
        return read_json_file(self.file(name))

    def write_npz(self, name: str, arrays: dict[str, np.ndarray]) -> None:
        write_atomic(self.file(name), _npz_bytes(arrays))

    def read_npz(self, name: str) -> dict[str, np.ndarray]:
        return read_npz_file(self.file(name))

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
        """The rows; the torn last line of a killed run is left out, a bad line before it is a DamagedRun."""
        path = self.file("history.jsonl")
        if not path.exists():
            return []
        rows = []
        lines = [line for line in path.read_bytes().split(b"\n") if line.strip()]
        for number, line in enumerate(lines, 1):
            try:
                rows.append(json.loads(line.decode("utf-8")))
            except ValueError as err:  # not UTF-8, or not JSON
                if number == len(lines):  # the torn last line of a killed run
                    break
                what = "UTF-8 text" if isinstance(err, UnicodeDecodeError) else "a JSON row"
                raise DamagedRun(path, f"line {number} of {len(lines)} is not {what}: garbled") from None
        return rows

    def committed(self) -> bool:
        """Whether the run has a checkpoint to go on from: False for a run with none yet (new, or killed before
        its first checkpoint: nothing is lost by starting it again). DamagedRun when the checkpoint, or the
        run.json, that its other files show was written is gone: starting afresh would overwrite its history."""
        if self.file("checkpoint.npz").exists():
            self.read_json("run.json")  # written before every checkpoint: a run without it cannot finish
            return True
        if self.exists():
            done = self.read_json("run.json").get("generations_done", 0)
            if done:
                raise DamagedRun(self.file("checkpoint.npz"), f"missing, though run.json says {done} generations "
                                 "were checkpointed: the run cannot go on; nothing was trained, history.jsonl is "
                                 "kept as it is", self._start_over())
            return False
        history = self.file("history.jsonl")
        if history.exists() and history.stat().st_size:
            raise DamagedRun(self.file("run.json"), "missing, though history.jsonl holds generations: the run "
                             "cannot go on; nothing was trained, history.jsonl is kept as it is", self._start_over())
        return False

    def _start_over(self) -> str:
        return (f"to train that run again from generation 0, move {self.path} away (or delete it) and run the "
                "same command again, or train into another --out")


def _plain(value):
    """JSON for numpy scalars and arrays."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} as JSON")
