"""Run fingerprints and `evaluate --reuse`: a revised curriculum retrains only the rows its revision changed,
and a reused run is the run training would have made, bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curricdsl.compiler import build
from curricdsl.evaluate import plan
from curricdsl.evaluate.evaluation import evaluate
from curricdsl.evaluate.fingerprint import run_fingerprint
from curricdsl.evaluate.runs import run_job
from curricdsl.learn.curriculum import strategy_settings
from curricdsl.learn.runstore import RunStore

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = (ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")
DELIVER = "    deliver: award 2 * deliver when deliver > 0 else punish away_flock * -deliver"
# lines inserted above everything: every rule moves, no kernel changes
SHIFT = "# a note\n# another note\n# a third\n"


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


def fingerprints(tmp_path, text: str, name: str = "c", seed: int = 1) -> dict[str, str]:
    path = tmp_path / f"{name}.curric"
    path.write_text(text, encoding="utf-8")
    compiled = build(path)
    settings = strategy_settings(compiled, {}, seed=seed)
    return {r.key: run_fingerprint(compiled, r, settings, None, True) for r in plan.rows(compiled) if r.trained}


def revised_drive(text: str) -> str:
    assert text.count(DELIVER) == 1
    return SHIFT + text.replace(DELIVER, DELIVER.replace("award 2 * deliver", "award 3 * deliver"))


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    return fingerprints(tmp_path_factory.mktemp("fp"), SHIPPED)


def test_moved_lines_and_a_renamed_revision_keep_every_fingerprint(tmp_path, shipped):
    moved = fingerprints(tmp_path, SHIFT + SHIPPED.replace("drive_quiet", "drive_silent"))
    assert moved.pop("formative/drive_silent") == shipped["formative/drive_quiet"]
    assert moved == {k: v for k, v in shipped.items() if k != "formative/drive_quiet"}


def test_a_changed_rule_changes_exactly_the_rows_that_use_it(tmp_path, shipped):
    changed = fingerprints(tmp_path, revised_drive(SHIPPED))
    differ = {k for k in shipped if changed[k] != shipped[k]}
    # drive_quiet and drive_once revise drive (the concurrent network sums collect_once and drive_once); the
    # driver's later stages train with drive too
    assert differ == {"formative/drive", "formative/drive_quiet", "formative/drive_around", "formative/drive_handover",
                      "summative/concurrent"}


def test_seed_start_and_settings_are_in_the_fingerprint(tmp_path, shipped):
    assert fingerprints(tmp_path, SHIPPED, seed=2) .keys() == shipped.keys()
    assert all(a != b for a, b in zip(fingerprints(tmp_path, SHIPPED, seed=2).values(), shipped.values()))
    moved_start = fingerprints(tmp_path, SHIPPED.replace("shepherd in box(115, 115, 130, 130)",
                                                         "shepherd in box(115, 115, 131, 130)"))
    # drive_env's start: the rows trained on drive_env (drive_around_env's discs do not repeat it)
    assert {k for k in shipped if moved_start[k] != shipped[k]} == {"formative/drive", "formative/drive_quiet"}
    bigger = fingerprints(tmp_path, SHIPPED.replace("population 50", "population 52"))
    assert all(bigger[k] != shipped[k] for k in shipped)


def test_a_revised_curriculum_reuses_the_unchanged_rows(smoke_evaluation, tmp_path):
    old, _ = smoke_evaluation
    path = tmp_path / "revised.curric"
    path.write_text(revised_drive(SHIPPED), encoding="utf-8")
    out = tmp_path / "revised"
    summary = evaluate(path, out, preset="smoke", log=lambda *a, **k: None, reuse=(old,))
    status = {o["job"]: o["status"] for o in summary["outcomes"] if not o["job"].startswith("summative seed")}
    assert status == {"formative/collect seed 1": "reused", "formative/drive seed 1": "finished",
                      "formative/collect_literal seed 1": "reused", "formative/drive_quiet seed 1": "finished",
                      "formative/collect_anywhere seed 1": "reused", "formative/drive_around seed 1": "finished", "formative/drive_handover seed 1": "finished",
                      "summative/concurrent seed 1": "finished", "summative/baseline seed 1": "reused"}
    for key in ("formative/collect", "formative/collect_literal", "summative/baseline"):
        a, b = RunStore(old / key / "seed-1"), RunStore(out / key / "seed-1")
        np.testing.assert_array_equal(a.read_npz("best_networks.npz")["final"],
                                      b.read_npz("best_networks.npz")["final"])
        assert b.read_json("run.json")["reused_from"] == str(old / key / "seed-1")
        assert b.read_json("run.json")["held_out"] == a.read_json("run.json")["held_out"]
    # the attribution names the rules where the revised file has them: three lines further down
    a = RunStore(old / "formative/collect/seed-1").read_npz("attribution.npz")
    b = RunStore(out / "formative/collect/seed-1").read_npz("attribution.npz")
    np.testing.assert_array_equal(b["line"], a["line"] + SHIFT.count("\n"))
    np.testing.assert_array_equal(b["per_rule"], a["per_rule"])
    assert [r["key"] for r in summary["rows"]] == [r["key"] for r in
                                                   evaluate(path, out, preset="smoke", log=lambda *a, **k: None)["rows"]]
    # the report says which runs were copied, and from where
    from curricdsl.report.build import report

    page = report(out, animate=False).markdown.read_text(encoding="utf-8")
    assert f"reused from {old / 'formative/collect/seed-1'}" in page
    assert f"reused from {old / 'formative/drive/seed-1'}" not in page


def test_a_reused_run_is_the_run_training_makes(smoke_evaluation, tmp_path):
    """The claim reuse rests on: train the row afresh, without --reuse, and get the same files' numbers."""
    old, _ = smoke_evaluation
    path = tmp_path / "moved.curric"
    path.write_text(SHIFT + SHIPPED, encoding="utf-8")
    compiled = build(path)
    row = next(r for r in plan.rows(compiled) if r.key == "formative/collect")
    from curricdsl.evaluate.presets import PRESETS

    p = PRESETS["smoke"]
    job = plan.Job("train", str(path), str(tmp_path / "fresh"), 1, row=row,
                   overrides=tuple(sorted(p.train_overrides().items())), held_out=p.held_out, record=True)
    assert run_job(job)["status"] == "finished"
    fresh, kept = RunStore(tmp_path / "fresh" / row.key / "seed-1"), RunStore(old / row.key / "seed-1")
    assert fresh.read_json("run.json")["fingerprint"] == kept.read_json("run.json")["fingerprint"]
    for name in ("best_networks.npz", "episodes.npz", "front.npz"):
        a, b = fresh.read_npz(name), kept.read_npz(name)
        assert a.keys() == b.keys()
        for k in a:
            np.testing.assert_array_equal(a[k], b[k], err_msg=f"{name}:{k}")


def test_reuse_refuses_a_missing_directory_and_the_output_itself(cli, smoke_evaluation, tmp_path):
    old, _ = smoke_evaluation
    path = ROOT / "curricula" / "shepherding.curric"
    res = cli("evaluate", str(path), "--preset", "smoke", "--out", str(tmp_path / "x"), "--reuse",
              str(tmp_path / "nowhere"))
    assert res.returncode == 2 and "--reuse" in res.stderr and "no such directory" in res.stderr
    assert "Traceback" not in res.stderr
    res = cli("evaluate", str(path), "--preset", "smoke", "--out", str(old), "--reuse", str(old))
    assert res.returncode == 2 and "is the --out directory itself" in res.stderr
