"""Reusing finished runs of other evaluations: a revised curriculum retrains only what its revision changed.

A run of another evaluation directory stands in for a job when its fingerprint (evaluate/fingerprint.py) is the
job's: the same kernels, settings, seed and code, so training again would give it bit for bit. It is copied,
never moved or linked, so neither directory can spoil the other, and its provenance says where it came from.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from curricdsl.learn.runstore import RunStore


def finished_runs(directory: Path):
    """(run directory, run.json) of every finished, held-out-evaluated run with a fingerprint under directory."""
    for info_path in sorted(directory.glob("*/*/seed-*/run.json")):
        try:
            info = json.loads(info_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # a damaged run is not a candidate; its own evaluation reports it
        if info.get("status") == "finished" and "held_out" in info and info.get("fingerprint"):
            yield info_path.parent, info


def find(directories, fingerprint: str) -> Path | None:
    """The first run with this fingerprint in the given evaluation directories, in the order given."""
    for directory in directories:
        for run, info in finished_runs(Path(directory)):
            if info["fingerprint"] == fingerprint:
                return run
    return None


def adopt(source: Path, target: Path, fingerprint: str, rule_labels: dict | None = None) -> None:
    """Copy the run `source` to `target` (replacing an unfinished run there) and record where it came from.
    `rule_labels` (evaluate.replay.rule_labels) renames the rules of its attribution, if it has one: equal
    kernels may sit on other lines of this curriculum.

    The copy goes to a sibling directory first and is renamed into place, so an interruption leaves either
    the old target or the whole copy, never half of one."""
    staging = target.with_name("." + target.name + ".reusing")  # hidden: no `seed-*` glob takes it for a run
    shutil.rmtree(staging, ignore_errors=True)
    shutil.copytree(source, staging)
    store = RunStore(staging)
    store.write_json("run.json", store.read_json("run.json") | {"reused_from": str(source),
                                                                "fingerprint": fingerprint})
    if rule_labels is not None and store.file("attribution.npz").exists():
        data = store.read_npz("attribution.npz")
        if len(rule_labels["index"]) == data["per_rule"].shape[1]:  # always, for equal kernels
            store.write_npz("attribution.npz", data | rule_labels)
    if target.exists():
        shutil.rmtree(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(staging, target)
