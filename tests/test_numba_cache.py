"""numba's cache directory is keyed by the kernels' sources, so that an edited kernel is never run stale."""

from __future__ import annotations

import os
import subprocess
import sys

from sim.numba_cache import key_numba_cache, sources_digest


def test_the_digest_follows_every_source(tmp_path):
    (tmp_path / "pkg").mkdir()
    kernel, constants = tmp_path / "pkg" / "world.py", tmp_path / "pkg" / "vocabulary.py"
    kernel.write_text("def step(): pass\n")
    constants.write_text("S_GCM = 3\n")
    before = sources_digest(tmp_path / "pkg")
    constants.write_text("S_GCM = 4\n")  # a constant a kernel freezes at compile time
    assert sources_digest(tmp_path / "pkg") != before
    assert sources_digest(kernel) != sources_digest(constants)
    assert sources_digest(tmp_path / "pkg") == sources_digest(tmp_path / "pkg")


def test_a_cache_directory_set_by_the_user_is_kept(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    key_numba_cache(tmp_path)
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")


def test_the_package_keys_the_cache_by_its_sources(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    # sim.world's kernels compile lazily: importing it compiles nothing
    code = "import curricdsl, numba, sim.world as w; print(numba.config.CACHE_DIR, w.sheep_scratch._cache._cache_path)"
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    where, cached = run.stdout.split()
    assert where.startswith(str(tmp_path / "curricdsl" / "numba-"))
    assert cached.startswith(where)
