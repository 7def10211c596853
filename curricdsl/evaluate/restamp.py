"""Give the finished runs of an evaluation the fingerprint of the code now (`curricc verify DIR --restamp`).

A fingerprint hashes the code that trains (evaluate/fingerprint.py), so any change there stops `--reuse` from
using earlier runs, even when the change keeps every number. Re-stamping says that the code now makes the same
runs; verify is what shows it: it runs only after `curricc verify` retrained a sample of the runs from nothing
and found them bit for bit the same, and found no other difference.
"""

from __future__ import annotations

from pathlib import Path

from curricdsl.evaluate import replay as R
from curricdsl.evaluate.presets import Preset


def restamp(directory: Path) -> list[str]:
    """Rewrite the fingerprint in run.json of every finished run of the evaluation in `directory`; returns
    the runs whose fingerprint changed."""
    from curricdsl.evaluate import plan
    from curricdsl.evaluate.runs import job_fingerprint

    replay = R.Replay(Path(directory))
    preset = Preset(**(replay.plan.get("preset") or {"name": "?"}))
    _, jobs, _ = plan.jobs(replay.compiled, R.curriculum_path(replay.directory), replay.directory, replay.seeds,
                           preset.train_overrides(), preset.held_out)
    changed = []
    for job in jobs:
        store = replay.store(job.row.key, job.seed)
        if not store.exists():
            continue
        info = store.read_json("run.json")
        if info.get("status") != "finished" or "held_out" not in info:
            continue
        fingerprint = job_fingerprint(replay.compiled, job)
        if info.get("fingerprint") != fingerprint:
            store.write_json("run.json", info | {"fingerprint": fingerprint})
            changed.append(f"{job.row.key}/seed-{job.seed}")
    return changed
