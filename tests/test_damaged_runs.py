"""A damaged run store (a file truncated, garbled, not an npz, or gone) is a clear error naming the file, what is
wrong and how to train the run again, never a traceback; and a run that lost its checkpoint is refused, its
history kept byte for byte."""

from __future__ import annotations

import json
import shutil

import pytest

from conftest import ROOT
from curricdsl.cli import main

HERD = str(ROOT / "docs" / "tutorial" / "herd.curric")
TINY = ["--skill", "driving", "--runs", "1", "--generations", "2", "--population", "10", "--episodes", "2"]
RUN = "herd/driving-drive/seed-1"  # the train store under --out
EVALUATED = "formative/drive/seed-1"  # a run store of the evaluation

pytestmark = pytest.mark.slow  # trains and evaluates: started first (conftest)


def curricc(capsys, *argv) -> tuple[int, str, str]:
    code = main([*argv])
    out, err = capsys.readouterr()
    return code, out, err


def truncate(path) -> None:
    path.write_bytes(path.read_bytes()[: max(1, path.stat().st_size // 3)])


def garble(path) -> None:
    path.write_bytes(b"\xff\xfe\x00 not text\n" + path.read_bytes())


def bad_crc(path) -> None:
    data = bytearray(path.read_bytes())
    data[200] ^= 0xFF  # inside the first array's bytes: the archive opens, its checksum fails
    path.write_bytes(bytes(data))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("trained") / "runs"
    assert main(["train", HERD, *TINY, "--out", str(out), "-q"]) == 0
    return out


@pytest.fixture
def unfinished(trained, tmp_path):
    """A copy of the trained store as an interrupted run leaves it: checkpointed, not yet evaluated."""
    out = tmp_path / "runs"
    shutil.copytree(trained, out)
    info = json.loads((out / RUN / "run.json").read_text())
    info.pop("held_out")
    (out / RUN / "run.json").write_text(json.dumps(info | {"status": "running"}))
    return out


@pytest.mark.parametrize("name, damage, problem", [
    ("run.json", truncate, "truncated"),
    ("settings.json", truncate, "truncated"),
    ("checkpoint.npz", truncate, "truncated or not an npz archive"),
    ("history.jsonl", garble, "line 1 of 3 is not UTF-8 text"),
])
def test_train_resume_names_the_damaged_file_and_the_way_out(unfinished, capsys, name, damage, problem):
    damage(unfinished / RUN / name)
    code, _, err = curricc(capsys, "train", HERD, *TINY, "--out", str(unfinished), "--resume", "-q")
    assert code == 2, err
    assert "internal error" not in err
    assert f"{unfinished / RUN / name}: {problem}" in err
    assert f"hint: delete {unfinished / RUN} and run the same `curricc train ... --resume` again" in err


def test_train_resume_refuses_a_run_that_lost_its_checkpoint_and_keeps_its_history(unfinished, capsys):
    history = (unfinished / RUN / "history.jsonl").read_bytes()
    (unfinished / RUN / "checkpoint.npz").unlink()
    for _ in range(2):  # and again: nothing was overwritten the first time
        code, _, err = curricc(capsys, "train", HERD, *TINY, "--out", str(unfinished), "--resume", "-q")
        assert code == 2, err
        assert f"{unfinished / RUN / 'checkpoint.npz'}: missing, though run.json says 2 generations" in err
        assert f"move {unfinished / RUN} away (or delete it)" in err and "another --out" in err
        assert (unfinished / RUN / "history.jsonl").read_bytes() == history


def test_train_refuses_a_history_without_its_run_json(unfinished, capsys):
    history = (unfinished / RUN / "history.jsonl").read_bytes()
    for name in ("run.json", "checkpoint.npz"):
        (unfinished / RUN / name).unlink()
    code, _, err = curricc(capsys, "train", HERD, *TINY, "--out", str(unfinished), "-q")
    assert code == 2, err
    assert f"{unfinished / RUN / 'run.json'}: missing, though history.jsonl holds generations" in err
    assert (unfinished / RUN / "history.jsonl").read_bytes() == history


# ---------------------------------------------------------------- an evaluation's run stores


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    out = tmp_path_factory.mktemp("evaluated") / "herd"
    assert main(["evaluate", HERD, "--preset", "smoke", "--out", str(out), "-q"]) == 0
    return out


@pytest.fixture
def evaluation(evaluated, tmp_path):
    out = tmp_path / "herd"
    shutil.copytree(evaluated, out)
    return out


@pytest.mark.parametrize("damage, problem", [(truncate, "truncated"), (lambda p: p.unlink(), "missing")])
def test_evaluate_names_a_damaged_run_json_every_time_and_trains_the_rest(evaluation, capsys, damage, problem):
    damage(evaluation / EVALUATED / "run.json")
    for _ in range(2):
        code, _, err = curricc(capsys, "evaluate", HERD, "--preset", "smoke", "--out", str(evaluation), "-q")
        assert code == 2, err
        assert "internal error" not in err and "Errno" not in err
        assert f"{evaluation / EVALUATED / 'run.json'}: {problem}" in err
        assert f"delete {evaluation / EVALUATED} and run the same `curricc evaluate ... --out {evaluation}`" in err
    summary = json.loads((evaluation / "summary.json").read_text())
    assert [o["status"] for o in summary["outcomes"]] == ["failed", "skipped"]


@pytest.mark.parametrize("name, damage, problem", [
    ("best_networks.npz", truncate, "truncated or not an npz archive"),
    ("episodes.npz", bad_crc, "damaged (a checksum fails)"),
    ("best_networks.npz", lambda p: p.unlink(), "missing"),
    ("history.jsonl", garble, "line 1 of 4 is not UTF-8 text"),
])
def test_verify_makes_a_damaged_file_a_difference(evaluation, capsys, name, damage, problem):
    damage(evaluation / EVALUATED / name)
    code, out, err = curricc(capsys, "verify", str(evaluation), "--retrain", "0", "-q")
    assert code == 1, out + err
    assert f"difference: {EVALUATED}/{name}: {problem}" in out
    assert f"delete {evaluation / EVALUATED} and run the same `curricc evaluate" in out


def test_report_shows_a_garbled_history_and_says_how_to_mend_it(evaluation, capsys):
    garble(evaluation / EVALUATED / "history.jsonl")
    code, out, err = curricc(capsys, "report", str(evaluation), "--no-animation", "--workers", "1", "-q")
    assert code == 0, err
    assert "internal error" not in err
    assert f"warning: {evaluation / EVALUATED / 'history.jsonl'}: line 1 is not a JSON row" in err
    assert f"hint: delete {evaluation / EVALUATED} and run the same `curricc evaluate" in err
