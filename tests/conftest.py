"""Shared test helpers: small worlds and episode batches."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def tutorial_variant(tmp_path: Path, old: str, new: str, name: str = "variant.curric") -> Path:
    """A copy of curricula/tutorial.curric in tmp_path with its first `old` replaced by `new`."""
    text = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def _numba_cache_dir() -> str:
    """A numba cache directory keyed by the hash of the hand-written kernel sources.

    numba's cache checks only the timestamp of the file that holds a cached function, not of the kernels
    it calls in other files, so an edited sim/world.py could leave a stale rollout in __pycache__. Keying
    the cache by all sources makes every test session run the code as it is now.
    """
    digest = hashlib.sha256()
    for path in sorted([*ROOT.glob("sim/*.py"), *ROOT.glob("curricdsl/learn/*.py")]):
        digest.update(path.read_bytes())
    return str(ROOT / ".pytest_cache" / f"numba-{digest.hexdigest()[:16]}")


def _use_fresh_numba_cache() -> None:
    # old cache directories are left alone: another test session may be using one right now
    os.environ.setdefault("NUMBA_CACHE_DIR", _numba_cache_dir())


_use_fresh_numba_cache()

REGEN = os.environ.get("CURRICDSL_REGEN") == "1"  # rewrite golden files instead of comparing


def converted_interrupt(calls: list | None = None):
    """A stand-in for a kernel call that numba dispatches: it sends this process a SIGINT and, as numba's dispatch
    once did in CI, turns the KeyboardInterrupt into a TypeError. Appends to `calls` each time it runs."""
    import signal
    import time

    def converted(*args, **kwargs):
        if calls is not None:
            calls.append(1)
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)  # the handler runs here and raises
        except KeyboardInterrupt:
            raise TypeError("_get_wrapper_address() missing 1 required positional argument: 'sig'") from None
        raise AssertionError("the SIGINT did not land")

    return converted


def run_cli(*args: str, cwd=None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run `curricc ARGS` as a subprocess (the installed entry point's module), capturing text output."""
    return subprocess.run(
        [sys.executable, "-m", "curricdsl", *args], capture_output=True, text=True, cwd=cwd, timeout=timeout
    )


@pytest.fixture
def cli():
    return run_cli


@pytest.fixture(scope="session")
def smoke_evaluation(tmp_path_factory):
    """The shipped curriculum evaluated once with the smoke preset: every row, one run, a few generations."""
    from curricdsl.evaluate.evaluation import evaluate

    out = tmp_path_factory.mktemp("smoke") / "shepherding"
    summary = evaluate(ROOT / "curricula" / "shepherding.curric", out, preset="smoke", log=lambda *a, **k: None)
    return out, summary


def pytest_collection_modifyitems(config, items):
    """The files marked slow first, the rest in their order: the tests run one file per process (pyproject's
    `--dist loadfile`), and the longest files started last would leave one process working alone at the end."""
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)  # a stable sort keeps each file's own order
