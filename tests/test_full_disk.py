"""A disk that fills up, or is read-only, under a command: the user's files stay whole, and the error names the
file, says the disk is full and what to do (exit 2), never `a file: no space left on device`."""

from __future__ import annotations

import errno
import os

import pytest

from conftest import ROOT
from curricdsl import cli
from curricdsl.files import write_atomic

TUTORIAL = ROOT / "curricula" / "tutorial.curric"


def _full_disk(monkeypatch):
    """The next fsync fails as it does on a full disk: no file named (the write of a full buffer fails so)."""
    def fsync(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", fsync)


def test_a_full_disk_names_the_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    target = tmp_path / "checkpoint.npz"
    target.write_bytes(b"the old checkpoint")
    _full_disk(monkeypatch)
    with pytest.raises(OSError) as caught:
        write_atomic(target, b"half a new one")
    assert caught.value.errno == errno.ENOSPC and caught.value.filename == str(target)
    assert target.read_bytes() == b"the old checkpoint"
    assert os.listdir(tmp_path) == ["checkpoint.npz"]  # no temporary file left behind


def test_a_name_of_250_bytes_is_written_though_its_temporary_file_is_longer(tmp_path):
    for name in ("a" * 247 + ".py", "é" * 123 + ".py"):  # 250 and 249 bytes; ".NAME.XXXXXXXX.tmp" would not fit
        write_atomic(tmp_path / name, "x = 1\n")
        assert (tmp_path / name).read_text() == "x = 1\n"
    assert len(os.listdir(tmp_path)) == 2


def test_fmt_on_a_full_disk_leaves_the_file_as_it_was(tmp_path, monkeypatch, capsys):
    messy = tmp_path / "messy.curric"
    messy.write_text(TUTORIAL.read_text().replace("goal:\n", "goal:   \n"))
    before = messy.read_bytes()
    _full_disk(monkeypatch)
    assert cli.main(["fmt", str(messy)]) == 2
    err = capsys.readouterr().err
    assert f"{messy}: cannot write it (No space left on device); the file is unchanged" in err
    assert "hint: the disk is full" in err
    assert messy.read_bytes() == before


def test_compile_to_a_full_disk_says_which_file_and_what_to_do(tmp_path, monkeypatch, capsys):
    out = tmp_path / "kernels.py"
    _full_disk(monkeypatch)
    assert cli.main(["compile", str(TUTORIAL), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"curricc compile: error: {out}: no space left on device\n  hint: the disk is full" in err
    assert not out.exists() and os.listdir(tmp_path) == []


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs Linux's /dev/full")
def test_compile_to_dev_full(cli):
    res = cli("compile", str(TUTORIAL), "-o", "/dev/full")
    assert res.returncode == 2
    assert "curricc compile: error: /dev/full: no space left on device" in res.stderr
    assert "Traceback" not in res.stderr


def test_the_hint_of_train_says_how_to_go_on():
    from curricdsl.commands.paths import os_error

    err = os_error(OSError(errno.ENOSPC, "No space left on device", "runs/seed-0/checkpoint.npz"),
                   cli._AGAIN["train"])
    assert err.message == "runs/seed-0/checkpoint.npz: no space left on device"
    assert "free some space" in err.hint and "--resume" in err.hint
    assert "read-only" in os_error(OSError(errno.EROFS, "Read-only file system", "x")).hint


def _disk_fills_in_training(monkeypatch, where):
    from curricdsl.evaluate import runs

    def train(job):
        raise OSError(errno.ENOSPC, "No space left on device", str(where / "checkpoint.npz"))

    monkeypatch.setattr(runs, "_train", train)


def test_a_full_disk_stops_an_evaluation_rather_than_failing_its_runs(tmp_path, monkeypatch, capsys):
    out = tmp_path / "results"
    _disk_fills_in_training(monkeypatch, out)
    status = cli.main(["evaluate", str(TUTORIAL), "--preset", "smoke", "--out", str(out), "-q"])
    err = capsys.readouterr().err
    assert status == 2, err
    assert f"curricc evaluate: error: {out / 'checkpoint.npz'}: no space left on device" in err
    assert "hint: the disk is full" in err and "finished runs are kept" in err
    # not recorded as a failed run of the curriculum, and no summary of runs that never trained
    assert not list(out.rglob("failed.json")) and not (out / "summary.json").exists()


def test_a_full_disk_in_a_history_append_names_the_run(tmp_path, monkeypatch, capsys):
    from curricdsl.learn.runstore import RunStore

    def append_history(self, row):  # an append's write names no file
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(RunStore, "append_history", append_history)
    status = cli.main(["train", str(TUTORIAL), "--skill", "driving", "--generations", "1", "--runs", "1",
                       "--population", "8", "--episodes", "1", "--out", str(tmp_path), "-q"])
    err = capsys.readouterr().err
    assert status == 2, err
    run = tmp_path / "tutorial" / "driving-drive" / "seed-0"
    assert f"curricc train: error: {run}: no space left on device" in err and "--resume" in err


def test_fmt_on_a_read_only_file_system_says_how_to_see_the_canonical_text(tmp_path, monkeypatch, capsys):
    messy = tmp_path / "messy.curric"
    messy.write_text(TUTORIAL.read_text().replace("goal:\n", "goal:   \n"))

    def mkstemp(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system", str(tmp_path / ".messy.curric.x.tmp"))

    monkeypatch.setattr("tempfile.mkstemp", mkstemp)
    assert cli.main(["fmt", str(messy)]) == 2
    err = capsys.readouterr().err
    assert f"hint: the file system is mounted read-only: `curricc fmt - < {messy}` prints the canonical text" in err
