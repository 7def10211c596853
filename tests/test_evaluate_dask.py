"""`--executor dask`: the same runs as the local pool, bit for bit, on a local Dask cluster; clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from curricdsl.evaluate.evaluation import evaluate
from curricdsl.learn.runstore import RunStore

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "curricula" / "shepherding.curric"


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


def test_a_local_dask_cluster_makes_the_local_pools_runs(smoke_evaluation, tmp_path):
    old, local = smoke_evaluation
    out = tmp_path / "dask"
    summary = evaluate(SHIPPED, out, preset="smoke", workers=2, executor="dask", log=lambda *a, **k: None)
    assert {o["status"] for o in summary["outcomes"]} == {"finished"}
    assert [r["key"] for r in summary["rows"]] == [r["key"] for r in local["rows"]]
    for mine, theirs in zip(summary["rows"], local["rows"]):
        assert mine["pass_rates"] == theirs["pass_rates"], mine["key"]
    trained = [d.relative_to(old) for d in sorted(old.glob("*/*/seed-1")) if (d / "best_networks.npz").exists()]
    assert len(trained) == 9  # every trained row of the shipped curriculum: 7 formative lines, concurrent, baseline
    for run in trained:
        np.testing.assert_array_equal(RunStore(out / run).read_npz("best_networks.npz")["final"],
                                      RunStore(old / run).read_npz("best_networks.npz")["final"])


def test_scheduler_flag_errors_are_usage_errors(cli, tmp_path):
    res = cli("evaluate", str(SHIPPED), "--preset", "smoke", "--out", str(tmp_path / "a"), "--scheduler",
              "tcp://127.0.0.1:9")
    assert res.returncode == 2 and "--scheduler needs --executor dask" in res.stderr
    res = cli("evaluate", str(SHIPPED), "--preset", "smoke", "--out", str(tmp_path / "b"), "--executor", "dask",
              "--scheduler", "tcp://127.0.0.1:9")
    assert res.returncode == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.parametrize("address, words", [
    ("nonsense", "missing port number"), ("tcp://host", "missing port number"), ("tcp://:abc", "abc"),
    ("http://host:80", "unknown scheme http://"),
])
def test_a_scheduler_address_dask_cannot_parse_is_refused_before_any_work(cli, tmp_path, address, words):
    res = cli("evaluate", str(SHIPPED), "--out", str(tmp_path / "out"), "--executor", "dask", "--scheduler", address)
    assert res.returncode == 2, res.stderr
    assert f"--scheduler {address}: not a Dask scheduler address" in res.stderr and words in res.stderr
    assert "internal error" not in res.stderr and "evaluating" not in res.stdout
    assert not (tmp_path / "out").exists()


def test_workers_beside_a_scheduler_are_refused(cli, tmp_path):
    res = cli("run", str(SHIPPED), "--out", str(tmp_path / "out"), "--executor", "dask", "--scheduler",
              "tcp://127.0.0.1:9", "--workers", "2")
    assert res.returncode == 2 and "--workers does not apply beside --scheduler" in res.stderr
