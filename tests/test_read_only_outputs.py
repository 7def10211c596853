"""Outputs on a read-only file system (or in a directory that cannot be written) are refused before any work,
with the reason: an existing --out, an existing -o file (it is replaced through a temporary file beside it), and
the report/ directory that `report` writes into."""

from __future__ import annotations

import os
from types import SimpleNamespace

import pytest

from conftest import ROOT
from curricdsl import cli
from curricdsl.commands.paths import output_directory, output_file
from curricdsl.errors import UsageError

TUTORIAL = ROOT / "curricula" / "tutorial.curric"


@pytest.fixture
def read_only(monkeypatch):
    """Make the directories put in the returned list read-only, as a `mount -o ro` does (root's chmod does not)."""
    frozen: list = []
    access, statvfs = os.access, os.statvfs

    def fake_access(path, mode, *a, **k):
        if mode & os.W_OK and any(os.path.samefile(path, d) for d in frozen if os.path.exists(path)):
            return False
        return access(path, mode, *a, **k)

    def fake_statvfs(path):
        if any(os.path.samefile(path, d) for d in frozen):
            return SimpleNamespace(f_flag=os.ST_RDONLY)
        return statvfs(path)

    monkeypatch.setattr(os, "access", fake_access)
    monkeypatch.setattr(os, "statvfs", fake_statvfs)
    return frozen


def test_an_existing_output_directory_that_cannot_be_written_is_refused(tmp_path, read_only):
    read_only.append(tmp_path)
    with pytest.raises(UsageError) as caught:
        output_directory(tmp_path, hint="choose another --out")
    assert caught.value.message == f"{tmp_path}: cannot write in this directory: it is on a read-only file system"
    assert caught.value.hint == "choose another --out"
    with pytest.raises(UsageError, match="cannot make this directory: .* is on a read-only file system"):
        output_directory(tmp_path / "new" / "runs")


def test_an_existing_file_in_a_read_only_directory_is_refused(tmp_path, read_only):
    old = tmp_path / "kernels.py"
    old.write_text("# old\n")
    read_only.append(tmp_path)
    with pytest.raises(UsageError) as caught:
        output_file(old)
    assert caught.value.message == f"{old}: cannot write it: {tmp_path} is on a read-only file system"
    output_file(os.devnull)  # written in place: its directory need not be writable


def test_train_into_a_read_only_out_stops_before_compiling(tmp_path, read_only, capsys):
    read_only.append(tmp_path)
    assert cli.main(["train", str(TUTORIAL), "--skill", "driving", "--generations", "1", "--runs", "1",
                     "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "read-only file system" in err and "hint: choose another --out" in err


def test_report_of_a_read_only_evaluation_is_refused_before_any_work(tmp_path, read_only, capsys):
    (tmp_path / "summary.json").write_text("{}")  # read only if the report got that far
    read_only.append(tmp_path)
    assert cli.main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"curricc report: error: {tmp_path / 'report'}: cannot make this directory: {tmp_path} is on a " \
           "read-only file system" in err
    assert "hint: copy the evaluation directory somewhere writable" in err
