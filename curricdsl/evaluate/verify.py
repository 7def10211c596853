"""`curricc verify DIR`: an evaluation checked against its networks and seeds. Every run's held-out episodes are
replayed from its best network and compared with its run.json, its stored episode files, the summative files
and summary.json (the diagnoses included); K sampled runs are retrained from nothing and compared bit for bit."""

from __future__ import annotations

import hashlib
import json
import random
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from curricdsl.errors import UsageError
from curricdsl.evaluate import replay as R
from curricdsl.evaluate.unfinished import is_unfinished, unfinished
from curricdsl.learn.loop import TIMING_FIELDS as TIMING
from curricdsl.learn.runstore import DamagedRun, RunStore, read_json_file


@dataclass
class Verified:
    replayed: int = 0  # runs and summative seeds replayed
    compared: int = 0  # figures and files compared
    retrained: list[str] = field(default_factory=list)
    differences: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # what could not be checked, and why

    def differ(self, what: str) -> None:
        self.differences.append(what)


# ---------------------------------------------------------------- comparisons


def arrays(name: str, stored: dict, replayed: dict, made: str = "replayed") -> list[str]:
    """Differences between two sets of arrays, bit for bit, each naming `name`, the key and the first value."""
    out = [f"{name}: `{k}` is stored but not {made}" for k in sorted(set(stored) - set(replayed))]
    out += [f"{name}: `{k}` is {made} but not stored" for k in sorted(set(replayed) - set(stored))]
    for key in sorted(set(stored) & set(replayed)):
        a, b = np.asarray(stored[key]), np.asarray(replayed[key])
        if a.dtype != b.dtype or a.shape != b.shape:
            out.append(f"{name}: `{key}` is {a.dtype}{list(a.shape)} stored, {b.dtype}{list(b.shape)} {made}")
        elif a.tobytes() != b.tobytes():
            unequal = _unequal(a, b)
            at = int(unequal[0]) if len(unequal) else 0
            where = tuple(int(i) for i in np.unravel_index(at, a.shape))
            out.append(f"{name}: `{key}` differs in {max(len(unequal), 1)} of {a.size} values (first at "
                       f"{list(where)}: {a.reshape(-1)[at].tolist()!r} stored, {b.reshape(-1)[at].tolist()!r} {made})")
    return out


def _unequal(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Flat indices where two arrays of one dtype and shape differ, bit for bit for floats (NaN included)."""
    a, b = np.ascontiguousarray(a).reshape(-1), np.ascontiguousarray(b).reshape(-1)
    if a.dtype.kind in "f" and a.itemsize in (2, 4, 8):
        return np.flatnonzero(a.view(f"u{a.itemsize}") != b.view(f"u{b.itemsize}"))
    return np.flatnonzero(a != b)


def records(name: str, stored: dict, replayed: dict, skip: tuple[str, ...] = (), made: str = "replayed") -> list[str]:
    """Differences between two JSON objects, field by field (exactly: the same run gives the same floats)."""
    out = []
    for key in sorted((set(stored) | set(replayed)) - set(skip)):
        if key not in replayed:
            out.append(f"{name}: `{key}` is {stored[key]!r} stored, and not {made}")
        elif key not in stored:
            out.append(f"{name}: `{key}` is missing; {made}, it is {replayed[key]!r}")
        elif stored[key] != replayed[key]:
            out.append(f"{name}: `{key}` is {stored[key]!r} stored, {replayed[key]!r} {made}")
    return out


def damaged(done: Verified, label: str, err: DamagedRun) -> None:
    """A file that cannot be read is a difference: what is stored is not what the run made."""
    done.differ(f"{label}/{err.path.name}: {err.problem} ({err.hint})")


def _file(store: RunStore, name: str, made: dict, done: Verified, label: str) -> None:
    """Compare a stored .npz with what the replay made; a run store without it is fine (it is recomputable)."""
    if made is None:
        return
    if store.file(name).exists():
        done.compared += 1
        try:
            stored = store.read_npz(name)
        except DamagedRun as err:
            return damaged(done, label, err)
        for d in arrays(f"{label}/{name}", stored, made):
            done.differ(d)


# ---------------------------------------------------------------- the parts


def _runs(replay: R.Replay, summary: dict, done: Verified, log) -> None:
    for entry in summary["rows"]:
        row = replay.rows.get(entry["key"])
        if row is None or not row.trained:
            continue
        for seed in replay.seeds:
            label = f"{row.key}/seed-{seed}"
            try:
                _run(replay, row, seed, label, done)
            except DamagedRun as err:
                damaged(done, label, err)
        log(f"replayed {row.key}")


def _run(replay: R.Replay, row, seed: int, label: str, done: Verified) -> None:
    store = replay.store(row.key, seed)
    if not store.exists() and store.file("settings.json").exists():  # written together, at the run's start
        store.read_json("run.json")  # DamagedRun: missing
    info = store.read_json("run.json") if store.exists() else {}
    if info.get("status") != "finished" or "held_out" not in info:
        done.notes.append(f"{label}: not finished, nothing to verify")
        return
    for read, name in ((store.read_json, "settings.json"), (store.read_npz, "front.npz"),
                       (lambda _: store.read_history(), "history.jsonl")):  # what the run is, readable
        try:
            read(name)
        except DamagedRun as err:
            damaged(done, label, err)
    held = replay.run(row.key, seed)
    done.replayed += 1
    done.compared += 1
    for d in records(f"{label}/run.json held_out", info["held_out"], held.report):
        done.differ(d)
    episodes = R.episodes_npz(held)
    _file(store, "episodes.npz", episodes, done, label)
    if replay.recorded(seed):
        _file(store, "generations.npz", replay.generations(row.key, seed), done, label)
        if row.kind != "concurrent":
            _file(store, "attribution.npz", replay.attribution(row.key, seed, episodes), done, label)


def _summative(replay: R.Replay, done: Verified, log) -> None:
    if replay.compiled.summative is None:
        return
    for seed in replay.seeds:
        path = replay.directory / "summative" / f"seed-{seed}.json"
        if not path.exists():
            done.notes.append(f"summative/seed-{seed}.json: missing, nothing to verify")
            continue
        missing = {}
        try:
            record = read_json_file(path)
            stored, left_out = record.get("variants", {}), record.get("missing") or {}
            variants = replay.summative(seed, missing=missing)
        except DamagedRun as err:  # summative/seed-S.json, or a network the comparison replays
            done.differ(f"summative/seed-{seed}.json: cannot be replayed: {err.message} ({err.hint})")
            continue
        except RuntimeError as err:  # a trained network the comparison needs is missing
            done.differ(f"summative/seed-{seed}.json: cannot be replayed: {err}")
            continue
        done.replayed += 1
        for name, why in missing.items():  # left out when evaluated too (its networks did not train): a note
            if name in left_out and name not in stored:
                done.notes.append(f"summative/seed-{seed}.json: `{name}` was not judged: {why}")
            else:
                done.differ(f"summative/seed-{seed}.json: `{name}` cannot be replayed: {why}")
        for name, held in variants.items():
            done.compared += 1
            if name not in stored:
                done.differ(f"summative/seed-{seed}.json: no `{name}`; the replay gives {held.report}")
                continue
            for d in records(f"summative/seed-{seed}.json {name}", stored[name], held.report):
                done.differ(d)
            store = RunStore(replay.directory / "summative" / name / f"seed-{seed}")
            _file(store, R.summative_file(name), R.episodes_npz(held), done, f"summative/{name}/seed-{seed}")
        log(f"replayed summative seed {seed}")


def _summary(replay: R.Replay, summary: dict, done: Verified, log) -> None:
    """summary.json against the summary the (verified) run stores give, and its diagnoses against a rerun."""
    from curricdsl.diagnose import diagnose
    from curricdsl.evaluate.evidence import gather
    from curricdsl.evaluate.summary import pass_rates, summarise

    rows = [replay.rows[e["key"]] for e in summary["rows"] if e["key"] in replay.rows]
    missing = [e["key"] for e in summary["rows"] if e["key"] not in replay.rows]
    for key in missing:
        done.differ(f"summary.json: row `{key}` is not a row of the curriculum")
    again = summarise(replay.directory, rows, replay.seeds, {})
    for old, new in zip((e for e in summary["rows"] if e["key"] in replay.rows), again["rows"]):
        done.compared += 1
        old = old | {"pass_rates": pass_rates(old)}
        # rows written before chains existed have no `after` / `needs`: a row without them has none
        old = {"after": "", "needs": []} | old if not new.get("after") and not new.get("needs") else old
        if any(r["success"] is None for r in old["pass_rates"]):  # schema 1 kept no per-run success
            new = new | {"pass_rates": [r | {"success": None} for r in new["pass_rates"]]}
        for d in records(f"summary.json row {old['key']}", old, new, made="from the run stores"):
            done.differ(d)
    if "diagnoses" in summary:
        findings = [f.as_json() for f in diagnose(gather(replay, summary["rows"], log).rows)]
        done.compared += 1
        stored = {(d["name"], d["row"]): d for d in summary["diagnoses"]}
        made = {(d["name"], d["row"]): d for d in findings}
        for key in sorted(set(stored) | set(made)):
            if key not in made:
                done.differ(f"summary.json diagnosis {key[0]} of {key[1]}: stored, not found again")
            elif key not in stored:
                done.differ(f"summary.json diagnosis {key[0]} of {key[1]}: found again, not stored")
            else:
                for d in records(f"summary.json diagnosis {key[0]} of {key[1]}", stored[key], made[key],
                                 made="diagnosed again"):
                    done.differ(d)
    else:
        done.notes.append("summary.json has no diagnoses (schema 1): not compared")


def _retrain(replay: R.Replay, summary: dict, count: int, sample_seed: int, done: Verified, log) -> None:
    """Train `count` sampled finished runs again from nothing, in a scratch directory, and compare every file."""
    from curricdsl.evaluate import plan
    from curricdsl.evaluate.presets import Preset
    from curricdsl.evaluate.runs import run_job

    candidates = [(row.key, seed) for e in summary["rows"] if (row := replay.rows.get(e["key"])) and row.trained
                  for seed in replay.seeds if _finished(replay.store(row.key, seed))]
    chosen = sorted(random.Random(sample_seed).sample(candidates, min(count, len(candidates))))
    preset = Preset(**(replay.plan.get("preset") or {"name": "?"}))
    path = R.curriculum_path(replay.directory)
    with tempfile.TemporaryDirectory(prefix="curricc-verify-") as scratch:
        _, jobs, _ = plan.jobs(replay.compiled, path, Path(scratch), replay.seeds, preset.train_overrides(),
                               preset.held_out)
        for key, seed in chosen:
            job = next(j for j in jobs if j.row.key == key and j.seed == seed)
            _upstream(replay, job, jobs, Path(scratch), log)
            log(f"retraining {key} seed {seed}")
            outcome = run_job(job)
            label = f"{key}/seed-{seed}"
            if outcome["status"] != "finished":
                done.differ(f"{label}: retraining {outcome['status']}: {outcome.get('error', '')}")
                continue
            done.retrained.append(label)
            try:
                _same_run(replay.store(key, seed), RunStore(Path(scratch) / key / f"seed-{seed}"), label, done)
            except DamagedRun as err:
                damaged(done, label, err)


def _finished(store: RunStore) -> bool:
    """A finished run, to sample for retraining (a damaged run.json is a difference _runs names)."""
    try:
        return store.exists() and store.read_json("run.json").get("status") == "finished"
    except DamagedRun:
        return False


def _upstream(replay: R.Replay, job, jobs, scratch: Path, log) -> None:
    """Put the runs a stage starts from into the scratch directory: the stored ones where they hold what the
    stage reads (the final population of the stage before, the final networks of the skills that hand over),
    else retrained there first, in turn from theirs (training is deterministic, so either gives the same run)."""
    import shutil

    from curricdsl.evaluate.runs import run_job

    for key in job.row.needs:
        target = scratch / key / f"seed-{job.seed}"
        if target.exists():
            continue
        stored = replay.store(key, job.seed)
        needed = "population.npz" if key == job.row.after else "best_networks.npz"
        if stored.file(needed).exists() and stored.file("run.json").exists():
            shutil.copytree(stored.path, target)
            continue
        before = next(j for j in jobs if j.row.key == key and j.seed == job.seed)
        _upstream(replay, before, jobs, scratch, log)
        log(f"retraining {key} seed {job.seed} first ({stored.path.name} has no {needed})")
        run_job(before)


def _same_run(old: RunStore, new: RunStore, label: str, done: Verified) -> None:
    for name in ("best_networks.npz", "front.npz", "episodes.npz", "generations.npz", "attribution.npz"):
        if old.file(name).exists() and new.file(name).exists():
            done.compared += 1
            for d in arrays(f"{label}/{name}", old.read_npz(name), new.read_npz(name), "retrained"):
                done.differ(d)
        elif old.file(name).exists():
            done.differ(f"{label}/{name}: stored, but the retrained run has none")
    old_history, new_history = old.read_history(), new.read_history()
    done.compared += 1
    if len(old_history) != len(new_history):
        done.differ(f"{label}/history.jsonl: {len(old_history)} generations stored, {len(new_history)} retrained")
    for g, (a, b) in enumerate(zip(old_history, new_history)):
        found = records(f"{label}/history.jsonl generation {g}", a, b, TIMING, "retrained")
        for d in found[:3]:
            done.differ(d)
        if found:
            break
    a, b = old.read_json("run.json"), new.read_json("run.json")
    for d in records(f"{label}/run.json", a, b, ("fingerprint", "reused_from"), "retrained"):
        done.differ(d)
    if a.get("fingerprint") and a.get("fingerprint") != b.get("fingerprint"):
        done.notes.append(f"{label}: the fingerprint differs (the code that trains changed since), the run does not")


# ---------------------------------------------------------------- the whole directory


def verify(directory: Path, retrain: int = 1, sample_seed: int = 0, log=lambda message: None) -> Verified:
    """Verify the evaluation in `directory`; UsageError when it is not one."""
    directory = Path(directory)
    try:
        summary = json.loads((directory / "summary.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        if is_unfinished(directory):
            raise unfinished(directory, "verify") from None
        raise UsageError(f"{directory} is not an evaluation directory (no summary.json)",
                         hint="`curricc evaluate FILE --out DIR` makes one") from None
    except (OSError, ValueError) as err:
        raise UsageError(f"{directory / 'summary.json'} is not readable JSON: {err}") from None
    if not isinstance(summary, dict) or not isinstance(summary.get("rows"), list):
        raise UsageError(f"{directory / 'summary.json'} has no `rows`: not a summary written by `curricc evaluate`")
    done = Verified()
    source = directory / "curriculum.curric"
    digest = hashlib.sha256(source.read_bytes()).hexdigest() if source.is_file() else None
    if digest != (summary.get("curriculum") or {}).get("hash"):
        done.differ(f"curriculum.curric: its sha256 {digest} is not summary.json's "
                    f"{(summary.get('curriculum') or {}).get('hash')}")
    replay = R.Replay(directory)
    _runs(replay, summary, done, log)
    _summative(replay, done, log)
    _summary(replay, summary, done, log)
    if retrain:
        _retrain(replay, summary, retrain, sample_seed, done, log)
    return done
