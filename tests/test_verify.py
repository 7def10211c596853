"""`curricc verify`: a smoke evaluation made here verifies (replays and a retrained run agree bit for bit), with
or without its recomputable files; any tampered file makes it exit 1 naming the difference."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from curricdsl.cli import main

BULK = ("episodes.npz", "summative_episodes.npz", "generations.npz", "checkpoint.npz", "attribution.npz")


@pytest.fixture(scope="module")
def evaluation_dir(smoke_evaluation, tmp_path_factory):
    source, _ = smoke_evaluation
    out = tmp_path_factory.mktemp("verify") / "evaluation"
    shutil.copytree(source, out, ignore=shutil.ignore_patterns("report"))
    return out


@pytest.fixture
def copy(evaluation_dir, tmp_path):
    target = tmp_path / "copy"
    shutil.copytree(evaluation_dir, target)
    return target


def verify(directory, capsys, *flags) -> tuple[int, str]:
    code = main(["verify", str(directory), "-q", *flags])
    return code, capsys.readouterr().out


def test_verify_passes_a_fresh_evaluation_and_retrains_a_run_bit_for_bit(evaluation_dir, cli):
    result = cli("verify", str(evaluation_dir), "--retrain", "1")
    assert result.returncode == 0, result.stdout + result.stderr
    last = result.stdout.strip().splitlines()[-1]
    assert last.endswith("no difference") and "1 run(s) retrained" in last
    assert "difference:" not in result.stdout


def test_verify_replays_a_run_store_without_its_recomputable_files(evaluation_dir, tmp_path, capsys):
    bare = tmp_path / "bare"
    shutil.copytree(evaluation_dir, bare, ignore=shutil.ignore_patterns(*BULK))
    code, out = verify(bare, capsys, "--retrain", "0")
    assert code == 0, out
    assert "10 runs and summative seeds replayed" in out


def _edit_json(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _edit_npz(path, key, change):
    data = dict(np.load(path))
    data[key] = change(data[key].copy())
    np.savez(path, **data)


def _bump(a):
    a.reshape(-1)[0] += 1
    return a


TAMPERS = {
    "run.json": (lambda d: _edit_json(d / "formative" / "drive" / "seed-1" / "run.json",
                                      lambda j: j["held_out"].update(passed=j["held_out"]["passed"] + 1)),
                 "formative/drive/seed-1/run.json held_out: `passed`"),
    "episodes": (lambda d: _edit_npz(d / "formative" / "collect" / "seed-1" / "episodes.npz", "shepherd", _bump),
                 "formative/collect/seed-1/episodes.npz: `shepherd` differs in 1 of"),
    "network": (lambda d: _edit_npz(d / "summative" / "baseline" / "seed-1" / "best_networks.npz", "final", _bump),
                "summative/baseline/seed-1/run.json held_out: `fitness`"),
    "summative": (lambda d: _edit_json(d / "summative" / "seed-1.json",
                                       lambda j: j["variants"]["expert"].update(mean_steps=1.5)),
                  "summative/seed-1.json expert: `mean_steps` is 1.5 stored"),
    "summary": (lambda d: _edit_json(d / "summary.json", lambda j: j["rows"][0]["pass_rates"][0].update(pass_rate=0.5)),
                "summary.json row formative/collect: `pass_rates`"),
    "diagnosis": (lambda d: _edit_json(d / "summary.json", lambda j: j["diagnoses"][0].update(value=0.123)),
                  "summary.json diagnosis farming of formative/collect: `value` is 0.123 stored"),
    "curriculum": (lambda d: (d / "curriculum.curric").write_text((d / "curriculum.curric").read_text() + "\n# x\n"),
                   "curriculum.curric: its sha256"),
}


@pytest.mark.parametrize("name", sorted(TAMPERS))
def test_a_tampered_file_makes_verify_exit_1_naming_it(copy, capsys, name):
    tamper, named = TAMPERS[name]
    tamper(copy)
    code, out = verify(copy, capsys, "--retrain", "0")
    assert code == 1
    differences = [line for line in out.splitlines() if line.startswith("difference: ")]
    assert any(named in line for line in differences), out
    assert out.strip().splitlines()[-1].endswith("difference(s)")


def test_a_retrained_run_that_differs_is_named(copy, capsys):
    # history.jsonl is verified only by retraining: every trained run is retrained here
    path = copy / "formative" / "collect" / "seed-1" / "history.jsonl"
    lines = path.read_text().splitlines()
    first = json.loads(lines[0]) | {"fitness_max": 1.0}
    path.write_text("\n".join([json.dumps(first), *lines[1:]]) + "\n")
    code, out = verify(copy, capsys, "--retrain", "6")
    assert code == 1
    assert "formative/collect/seed-1/history.jsonl generation 0: `fitness_max` is 1.0 stored" in out
    assert "6 run(s) retrained" in out


def test_verify_of_a_directory_that_is_no_evaluation_exits_2(tmp_path, capsys):
    assert main(["verify", str(tmp_path)]) == 2
    assert "not an evaluation directory" in capsys.readouterr().err
    assert main(["verify", str(tmp_path), "--retrain", "-1"]) == 2
    capsys.readouterr()
    (tmp_path / "summary.json").write_text("{}\n")  # a file where DIR should be: said so, not its summary.json
    assert main(["verify", str(tmp_path / "summary.json")]) == 2
    assert f"{tmp_path / 'summary.json'}: is a file, not an evaluation directory" in capsys.readouterr().err


def test_restamp_gives_runs_the_code_nows_fingerprint_after_a_clean_verify(copy, capsys):
    from curricdsl.evaluate.restamp import restamp
    from curricdsl.learn.runstore import RunStore

    runs = sorted(p.parent for p in copy.glob("*/*/seed-*/run.json"))
    for run in runs:  # as if stamped by older code
        _edit_json(run / "run.json", lambda d: d.update(fingerprint="0" * 64))
    assert restamp(copy) and all(RunStore(r).read_json("run.json")["fingerprint"] != "0" * 64 for r in runs)
    for run in runs:
        _edit_json(run / "run.json", lambda d: d.update(fingerprint="0" * 64))
    code, out = verify(copy, capsys, "--restamp", "--retrain", "1")
    assert code == 0 and f"restamped {len(runs)} run(s)" in out, out
    assert restamp(copy) == []  # the fingerprints are now the code's


def test_restamp_refuses_when_something_differs_or_nothing_is_retrained(copy, capsys):
    run = sorted(copy.glob("formative/*/seed-1/run.json"))[0]
    _edit_json(run, lambda d: d.update(fingerprint="0" * 64))
    _edit_npz(run.parent / "best_networks.npz", "final", lambda a: a + 1e-9)
    code, out = verify(copy, capsys, "--restamp", "--retrain", "1")
    assert code == 1 and "nothing restamped" in out
    assert json.loads(run.read_text())["fingerprint"] == "0" * 64
    assert main(["verify", str(copy), "-q", "--restamp", "--retrain", "0"]) == 2
