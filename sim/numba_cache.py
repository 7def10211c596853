"""Where numba keeps compiled kernels: a directory keyed by the hash of the kernels' sources.

numba's on-disk cache checks only the timestamp of the file that holds a cached function, not of the files
whose kernels it inlines: after an edit of sim/world.py, the rollout of sim/rollout.py (which inlines the
sheep step) would load stale machine code from __pycache__ and run the old step. Keying the cache directory
by every source file makes an edit anywhere a fresh compile. A NUMBA_CACHE_DIR set by the user (the tests
set one) is left alone.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path


def sources_digest(*sources: Path) -> str:
    """sha256 of the .py files given and of every one under the directories given (names and contents, in
    order)."""
    digest = hashlib.sha256()
    for source in map(Path, sources):
        for path in sorted(source.rglob("*.py")) if source.is_dir() else [source]:
            digest.update(path.name.encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def key_numba_cache(*sources: Path) -> None:
    """Point numba's cache at <user cache>/curricdsl/numba-<digest of the sources>, unless NUMBA_CACHE_DIR is
    set. The sources are the files of the kernels and of the constants they read (numba freezes globals).
    Affects the kernels decorated after the call: call it before importing them. Through the environment, so
    that numba need not be imported yet (it reads NUMBA_CACHE_DIR when it is) and worker processes inherit it."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    home = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    os.environ["NUMBA_CACHE_DIR"] = str(home / "curricdsl" / f"numba-{sources_digest(*sources)[:16]}")
    numba = sys.modules.get("numba")
    if numba is not None:  # imported already: its config has read the environment
        numba.config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
