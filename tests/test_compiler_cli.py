"""`curricc compile` as a user runs it: outputs, -o, exit statuses, diagnostics."""

from __future__ import annotations

import json
from pathlib import Path

from curricdsl.compiler import generate

ROOT = Path(__file__).resolve().parent.parent
SHEPHERDING = "curricula/shepherding.curric"


def test_prints_the_module(cli):
    out = cli("compile", SHEPHERDING, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout == generate((ROOT / SHEPHERDING).read_bytes(), SHEPHERDING).code


def test_writes_with_o_and_emits_ir_ast_json(cli, tmp_path):
    target = tmp_path / "kernels.py"
    out = cli("compile", SHEPHERDING, "-o", str(target), cwd=ROOT)
    assert out.returncode == 0 and out.stdout == "" and "def reward_collect(prev, cur):" in target.read_text()
    ir = cli("compile", SHEPHERDING, "--emit", "ir", cwd=ROOT)
    assert ir.returncode == 0 and "instruction collect" in ir.stdout and "(prev shepherd:v)" in ir.stdout
    tree = json.loads(cli("compile", SHEPHERDING, "--emit", "ast", cwd=ROOT).stdout)
    assert tree["kind"] == "curriculum" and tree["name"] == "shepherding"
    data = json.loads(cli("compile", SHEPHERDING, "--emit", "json", cwd=ROOT).stdout)
    assert data["n_obs"] == 9 and "reward_concurrent" in data["kernels"]
    assert data["instructions"]["collect"]["rules"][1]["label"] == "heading"
    assert data["assessments"]["drive_env"]["shepherd"]["kind"] == "in_box"


def test_errors_exit_1_with_diagnostics(cli, tmp_path):
    bad = tmp_path / "bad.curric"
    bad.write_text((ROOT / SHEPHERDING).read_text().replace("on collect_env\n", "on colect_env\n", 1))
    out = cli("compile", str(bad))
    assert out.returncode == 1 and out.stdout == ""
    assert f"{bad}:" in out.stderr and "error[E0" in out.stderr and "colect_env" in out.stderr


def test_unreadable_exit_2(cli, tmp_path):
    out = cli("compile", str(tmp_path / "none.curric"))
    assert out.returncode == 2 and "no such file" in out.stderr
    out = cli("compile", str(tmp_path))
    assert out.returncode == 2
