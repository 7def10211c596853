"""`curricc run`, the README's main job: compile, evaluate, report in one command."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


def test_run_makes_summary_and_report(cli, tmp_path):
    out = tmp_path / "tutorial"
    res = cli("run", str(ROOT / "curricula" / "tutorial.curric"), "--preset", "smoke", "--out", str(out))
    assert res.returncode == 0, res.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert [r["key"] for r in summary["rows"]] == ["formative/drive"]
    assert (out / "report" / "report.html").stat().st_size > 10_000
    assert (out / "report" / "report.md").exists()
    assert "compiled" in res.stdout and "report.html" in res.stdout
    bench = cli("bench", "report", str(out), "--workers", "2", "--no-animation", "--json")
    assert bench.returncode == 0, bench.stderr
    figures = json.loads(bench.stdout)
    assert figures["same_page"] and figures["seconds_one_process"] > 0 and figures["workers"] == 2
    assert not (out / "workers-1").exists()  # it built copies elsewhere: the evaluation is left as it was


def test_run_stops_before_training_on_a_broken_curriculum(cli, tmp_path):
    bad = tmp_path / "bad.curric"
    bad.write_text((ROOT / "curricula" / "tutorial.curric").read_text().replace("dist(gcm, goal) <=", "dist(gcm) <="))
    res = cli("run", str(bad), "--preset", "smoke", "--out", str(tmp_path / "out"))
    assert res.returncode == 1
    assert "bad.curric:" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out").exists()
