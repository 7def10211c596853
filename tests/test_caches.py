"""numba's cache and the build directory when they cannot be written: curricdsl uses a directory of its own
under the temporary directory and says so once, rather than numba's silent fallback to `__pycache__` beside
the kernels (keyed by one file's timestamp: stale kernels after an edit) or an error at the build."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT
from curricdsl import caches, cli
from sim.numba_cache import sources_digest

TUTORIAL = ROOT / "curricula" / "tutorial.curric"
SOURCES = [ROOT / "sim", *(ROOT / "curricdsl" / d for d in ("learn", "gym", "bench", "compiler/emit.py"))]


def _imported(env: dict, tmp_path: Path) -> list[str]:
    """NUMBA_CACHE_DIR and the note after `import curricdsl` in a fresh process with `env`."""
    base = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    code = "import os, curricdsl.caches as c; print(os.environ['NUMBA_CACHE_DIR']); print(c.note())"
    run = subprocess.run([sys.executable, "-c", code], env=base | {"TMPDIR": str(tmp_path / "tmp")} | env,
                         capture_output=True, text=True, check=True)
    return run.stdout.splitlines()


def test_the_cache_is_keyed_by_every_kernel_source_not_sims_alone(tmp_path):
    where, note = _imported({"XDG_CACHE_HOME": str(tmp_path)}, tmp_path)
    assert where == str(tmp_path / "curricdsl" / f"numba-{sources_digest(*SOURCES)[:16]}")
    assert note == "None"


def test_a_relative_xdg_cache_home_is_ignored(tmp_path):
    where, _ = _imported({"XDG_CACHE_HOME": "relative/cache", "HOME": str(tmp_path)}, tmp_path)
    assert where.startswith(str(tmp_path / ".cache" / "curricdsl" / "numba-"))


@pytest.mark.parametrize("variable", ["NUMBA_CACHE_DIR", "XDG_CACHE_HOME"])
def test_an_unwritable_cache_falls_back_to_our_own_with_a_note(tmp_path, variable):
    (tmp_path / "a-file").write_text("")
    (tmp_path / "tmp").mkdir()
    where, note = _imported({variable: str(tmp_path / "a-file" / "cache")}, tmp_path)
    assert where == str(tmp_path / "tmp" / f"curricdsl-{os.getuid()}" / f"numba-{sources_digest(*SOURCES)[:16]}")
    assert Path(where).is_dir()
    assert f"cannot be written (not a directory): compiled kernels are kept in {where}" in note


def test_the_command_line_says_the_note(tmp_path):
    (tmp_path / "a-file").write_text("")
    (tmp_path / "tmp").mkdir()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "a-file" / "numba"), TMPDIR=str(tmp_path / "tmp"))
    res = subprocess.run([sys.executable, "-m", "curricdsl", "report", str(tmp_path / "none")], env=env,
                         capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.startswith(f"curricc report: note: numba's cache directory {tmp_path / 'a-file' / 'numba'} "
                                 "cannot be written")
    check = subprocess.run([sys.executable, "-m", "curricdsl", "check", str(TUTORIAL)], env=env,
                           capture_output=True, text=True)
    assert "note" not in check.stderr  # check compiles no kernels


def _unwritable_build(tmp_path, monkeypatch) -> Path:
    """A curriculum whose build directory beside it, and the user's cache, cannot be made (a file is there)."""
    source = tmp_path / "herd.curric"
    source.write_text(TUTORIAL.read_text())
    (tmp_path / ".curricc").write_text("")
    (tmp_path / "cache").write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    monkeypatch.delenv("CURRICC_BUILD_DIR", raising=False)
    monkeypatch.setattr(caches, "_notes", [])
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # read TMPDIR again
    (tmp_path / "tmp").mkdir()
    return source


def test_an_unwritable_build_directory_falls_back_to_our_own(tmp_path, monkeypatch):
    source = _unwritable_build(tmp_path, monkeypatch)
    caches.use_writable_build_directory(source)
    own = tmp_path / "tmp" / f"curricdsl-{os.getuid()}" / "build"
    assert os.environ["CURRICC_BUILD_DIR"] == str(own)
    assert f"generated modules are kept in {own}" in caches.note()


def test_an_unwritable_curricc_build_dir_is_the_users_to_change(tmp_path, monkeypatch, capsys):
    source = _unwritable_build(tmp_path, monkeypatch)
    monkeypatch.setenv("CURRICC_BUILD_DIR", str(tmp_path / "cache" / "build"))
    assert cli.main(["train", str(source), "--skill", "driving", "--generations", "1", "--runs", "1",
                     "--out", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err
    assert f"CURRICC_BUILD_DIR={tmp_path / 'cache' / 'build'}: cannot write the build directory (not a directory)" in err
    assert "hint: point CURRICC_BUILD_DIR at a writable directory" in err
    assert not (tmp_path / "runs").exists()
