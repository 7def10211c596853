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


def test_writes_with_o_and_emits_ir_ast_json(tmp_path, capsys, monkeypatch):
    from curricdsl.cli import main

    monkeypatch.chdir(ROOT)

    def compile_(*args) -> str:
        assert main(["compile", SHEPHERDING, *args]) == 0
        return capsys.readouterr().out

    target = tmp_path / "kernels.py"
    assert compile_("-o", str(target)) == "" and "def reward_collect(prev, cur):" in target.read_text()
    ir = compile_("--emit", "ir")
    assert "instruction collect" in ir and "(prev shepherd:v)" in ir
    tree = json.loads(compile_("--emit", "ast"))
    assert tree["kind"] == "curriculum" and tree["name"] == "shepherding"
    data = json.loads(compile_("--emit", "json"))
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


def test_bench_reward_runs_on_a_tiny_budget():
    import argparse

    from curricdsl.bench import BENCHES, compile as bench_compile, reward

    assert {"reward", "compile"} <= set(BENCHES) and bench_compile.DESCRIPTION
    parser = argparse.ArgumentParser()
    reward.add_arguments(parser)
    args = parser.parse_args(["--sheep", "10", "--steps", "30", "--episodes", "1", "--repeat", "1"])
    args.json = True
    figures = reward.run(args)
    assert [r["instruction"] for r in figures["rows"]] == ["collect", "drive"]
    for row in figures["rows"]:
        assert row["ratio"] > 0 and 0 < row["share_of_step"] < 1 and row["reward_pass_ns_compiled"] > 0
