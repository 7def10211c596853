"""`curricc run`, the README's main job: compile, evaluate, report in one command."""

from __future__ import annotations

import json

from conftest import ROOT


def test_run_makes_summary_and_report(cli, tmp_path):
    out = tmp_path / "tutorial"
    res = cli("run", str(ROOT / "curricula" / "tutorial.curric"), "--preset", "smoke", "--out", str(out))
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert [r["key"] for r in summary["rows"]] == ["formative/drive"]
    assert (out / "report" / "report.html").stat().st_size > 10_000
    assert (out / "report" / "report.md").exists()
    assert "compiled" in res.stdout and "report.html" in res.stdout


def test_run_stops_before_training_on_a_broken_curriculum(cli, tmp_path):
    bad = tmp_path / "bad.curric"
    bad.write_text((ROOT / "curricula" / "tutorial.curric").read_text().replace("dist(gcm, goal) <=", "dist(gcm) <="))
    res = cli("run", str(bad), "--preset", "smoke", "--out", str(tmp_path / "out"))
    assert res.returncode == 1
    assert "bad.curric:" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()
