"""What one job of an evaluation does: train a row's run and evaluate it on held-out episodes, or run the
summative comparison for one seed. Each job reads and writes only its own files, so jobs run in any order
and in parallel, and a finished job is never redone."""

from __future__ import annotations

import json
from pathlib import Path

from curricdsl.evaluate import replay, reuse
from curricdsl.evaluate.fingerprint import run_fingerprint
from curricdsl.evaluate.plan import Job
from curricdsl.files import out_of_room, with_file
from curricdsl.interrupts import interrupted
from curricdsl.learn.loop import train
from curricdsl.learn.runstore import DamagedRun, RunStore

_COMPILED: dict[str, object] = {}


def compiled_for(path: str):
    """The compiled curriculum, built once per process (warm builds come from the content-hash cache)."""
    from curricdsl.compiler import build

    if path not in _COMPILED:
        _COMPILED[path] = build(path)
    return _COMPILED[path]


def run_dir(job: Job, row=None) -> Path:
    row = row or job.row
    return Path(job.out) / row.key / f"seed-{job.seed}"


def run_job(job: Job) -> dict:
    """Do one job; returns {"job", "status": finished|skipped|failed, ...}. Never raises for the job's own errors."""
    try:
        if job.kind == "train":
            return _train(job)
        return _summative(job)
    except KeyboardInterrupt:
        raise
    except Exception as err:  # reported, and the other jobs go on
        if out_of_room(err):  # not the run's failure: the disk's, and the next runs' writes would fail too
            raise with_file(err, run_dir(job) if job.row is not None else Path(job.out) / "summative") from None
        if interrupted():  # a Ctrl-C that numba's dispatch turned into another error: not the run's failure
            raise KeyboardInterrupt from err
        from curricdsl.errors import said

        message = said(err)
        damaged = isinstance(err, DamagedRun)  # not retrained over: the user says so by deleting the run
        message += f"; {err.hint}" if damaged else ""
        target = run_dir(job) if job.row is not None else Path(job.out) / "summative"
        target.mkdir(parents=True, exist_ok=True)
        (target / "failed.json").write_text(json.dumps({"job": job.name, "error": message}) + "\n")
        return {"job": job.name, "status": "failed", "error": message} | ({"damaged": True} if damaged else {})


def job_settings(compiled, job: Job):
    """The TrainSettings of a training job: the strategy, its formative line's own settings, the preset, its seed."""
    from curricdsl.learn.curriculum import strategy_settings

    row = job.row
    line = next((dict(f.settings) for f in compiled.formative_lines if f"formative/{f.name}" == row.key), {})
    return strategy_settings(compiled, line, **dict(job.overrides), seed=job.seed)


def job_fingerprint(compiled, job: Job) -> str:
    return run_fingerprint(compiled, job.row, job_settings(compiled, job), job.held_out, job.record,
                           upstream_fingerprints(job))


def upstream_fingerprints(job: Job) -> tuple[str, ...]:
    """The fingerprints of the runs a job starts from (its row's needs, seed for seed): a run is the same only
    if what it started from is. WorkError when one is not finished."""
    from curricdsl.errors import WorkError

    found = []
    for key in job.row.needs:
        store = RunStore(Path(job.out) / key / f"seed-{job.seed}")
        info = store.read_json("run.json") if store.exists() else {}
        if info.get("status") != "finished" or not info.get("fingerprint"):
            raise WorkError(f"{job.row.key} seed {job.seed} starts from {key} seed {job.seed}, which has not "
                            "finished (its training failed or was not run)")
        found.append(info["fingerprint"])
    return tuple(found)


def _train(job: Job) -> dict:
    compiled = compiled_for(job.curriculum)
    store = RunStore(run_dir(job))
    if store.exists() and store.read_json("run.json").get("status") == "finished" and \
            "held_out" in store.read_json("run.json"):
        return {"job": job.name, "status": "skipped"}
    (store.path / "failed.json").unlink(missing_ok=True)
    row = job.row
    settings = job_settings(compiled, job)
    fingerprint = run_fingerprint(compiled, row, settings, job.held_out, job.record, upstream_fingerprints(job))
    source = reuse.find(job.reuse, fingerprint)
    if source is not None:
        labels = replay.rule_labels(compiled, row.instruction) if row.kind != "concurrent" else None
        reuse.adopt(source, store.path, fingerprint, labels)
        return {"job": job.name, "status": "reused", "from": str(source),
                "pass_rate": store.read_json("run.json")["held_out"]["pass_rate"]}
    prob = replay.problem(compiled, row, Path(job.out), job.seed)
    start = RunStore(Path(job.out) / row.after / f"seed-{job.seed}").read_npz("population.npz")["params"] \
        if row.after else None
    result = train(prob, settings, out=store.path, resume=True, start=start)
    held = replay.held_out(prob, result.best, job.seed, job.held_out)
    # now, before the recorded generations replay episode 0 again: the last call made the held-out starts
    extra = {"hand_over": prob.assessment.starts.record()} if prob.assessment.starts is not None else {}
    episodes = replay.episodes_npz(held)
    store.write_npz("episodes.npz", episodes)
    if job.record:
        store.write_npz("generations.npz", replay.generations(prob, store.read_npz("best_networks.npz"), job.seed))
        if row.kind != "concurrent":
            store.write_npz("attribution.npz", replay.attribution(compiled, row.instruction, episodes))
    store.write_json("run.json", store.read_json("run.json") | {"held_out": held.report,
                                                                "fingerprint": fingerprint} | extra)
    return {"job": job.name, "status": "finished", "pass_rate": held.report["pass_rate"]}


def _summative(job: Job) -> dict:
    compiled = compiled_for(job.curriculum)
    out = Path(job.out) / "summative" / f"seed-{job.seed}.json"
    if out.exists() and not _missing(out):
        return {"job": job.name, "status": "skipped"}
    store_dir = Path(job.out) / "summative"
    results, missing = {}, {}
    for name, held in replay.summative(compiled, Path(job.out), job.seed, job.held_out, missing=missing).items():
        results[name] = held.report
        RunStore(store_dir / name / f"seed-{job.seed}").write_npz(replay.summative_file(name),
                                                                   replay.episodes_npz(held))
    from curricdsl.files import write_atomic

    # a variant whose networks did not train is left out, not the others with it (the expert needs none); the
    # file says which, so that the job is done again once they are there
    write_atomic(out, json.dumps({"seed": job.seed, "assessment": compiled.summative.assessment,
                                  "assessments": list(compiled.summative.assessments), "variants": results}
                                 | ({"missing": missing} if missing else {}), indent=2, sort_keys=True) + "\n")
    if missing:
        said = "; ".join(f"{name}: {why}" for name, why in missing.items())
        return {"job": job.name, "status": "failed",
                "error": f"{said}; judged without it: {', '.join(results) or 'nothing'}"}
    return {"job": job.name, "status": "finished"}


def _missing(path: Path) -> dict:
    """The variants a summative/seed-S.json left out for want of networks ({} for a damaged file: verify's)."""
    try:
        return json.loads(path.read_text(encoding="utf-8")).get("missing") or {}
    except (OSError, ValueError, AttributeError):
        return {}
