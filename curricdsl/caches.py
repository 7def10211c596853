"""numba's cache and the build directory, somewhere curricdsl can write: else a note, and a directory of its own.

numba keeps compiled kernels in NUMBA_CACHE_DIR; when that cannot be written it falls back, without a word, to
`__pycache__` beside the kernels' sources, the cache keyed by one file's timestamp that sim.numba_cache exists to
avoid (an edit of sim/world.py left sim/rollout.py's rollout running the old step). The build directory
(compiler/build.py) falls back from beside the curriculum to the user's cache, and past that failed with
`~/.cache: read-only file system`. Both fall back here to a directory under the temporary directory, owned by
the user, and say so once (`note`): kernels then compile again once per boot, not in every process.
"""

from __future__ import annotations

import os
from pathlib import Path

from curricdsl.errors import UsageError

_notes: list[str] = []


def notes() -> list[str]:
    """What curricdsl had to do about an unwritable cache, one line each, for the command line to say."""
    return list(_notes)


def note() -> str | None:
    """The notes as one line (None: nothing to say)."""
    return "; ".join(_notes) or None


def cache_home() -> Path:
    """$XDG_CACHE_HOME if it is an absolute path (the XDG spec ignores a relative one), else ~/.cache."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if os.path.isabs(xdg):
        return Path(xdg)
    home = os.path.expanduser("~")  # "~" itself when neither HOME nor the password database says
    return Path(home if os.path.isabs(home) else _temporary_directory()) / ".cache"


def _temporary_directory() -> str:
    import tempfile  # here: its import costs `curricc --version` a tenth of its time

    return tempfile.gettempdir()


def problem(directory: Path) -> str | None:
    """Why `directory` cannot be made and written (None when it can), tried as numba tries its cache's: by
    making it and a file in it (root's access() says yes on a read-only file system's directory)."""
    probe = Path(directory) / f".curricdsl-probe-{os.getpid()}"
    try:
        os.makedirs(directory, exist_ok=True)
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600))
        os.unlink(probe)
    except OSError as exc:
        cause = exc.strerror or str(exc)
        return cause[:1].lower() + cause[1:]
    return None


def own_directory(name: str) -> Path | None:
    """<tmp>/curricdsl-<uid>/<name>, made owner-only (None when it cannot be, or is another user's: numba
    loads machine code from its cache, which must not be anyone else's to write)."""
    base = Path(_temporary_directory()) / f"curricdsl-{os.getuid()}"
    try:
        os.makedirs(base, mode=0o700, exist_ok=True)
        if os.stat(base).st_uid != os.getuid():
            return None
    except OSError:
        return None
    directory = base / name
    return directory if problem(directory) is None else None


def key_numba_cache(sim_dir: Path, *sources: Path) -> None:
    """Key numba's cache by the digest of sim's and curricdsl's kernel sources (unless the user set
    NUMBA_CACHE_DIR), in a directory that can be written. sim's own import has keyed it by sim's sources
    alone, setting NUMBA_CACHE_DIR: that one is taken for unset, or an edit of curricdsl.learn's kernels would
    keep the old cache."""
    from sim.numba_cache import sources_digest

    given = os.environ.get("NUMBA_CACHE_DIR")
    sims = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "curricdsl" / \
        f"numba-{sources_digest(sim_dir)[:16]}"  # what sim.numba_cache set
    keyed = cache_home() / "curricdsl" / f"numba-{sources_digest(sim_dir, *sources)[:16]}"
    _use_writable_numba_cache(Path(given) if given and given != str(sims) else keyed, keyed.name)


def _use_writable_numba_cache(directory: Path, name: str) -> None:
    """Point numba's cache at `directory` if it can be written, else at one of curricdsl's own."""
    why = problem(directory)
    if why is not None:
        fallback = own_directory(name)
        if fallback is None:
            _notes.append(f"numba's cache directory {directory} cannot be written ({why}), nor one under "
                          f"{_temporary_directory()}: set NUMBA_CACHE_DIR to a writable directory")
            return
        _notes.append(f"numba's cache directory {directory} cannot be written ({why}): compiled kernels are "
                      f"kept in {fallback} (set NUMBA_CACHE_DIR to choose)")
        directory = fallback
    os.environ["NUMBA_CACHE_DIR"] = str(directory)
    import sys

    numba = sys.modules.get("numba")
    if numba is not None:  # imported already: its config has read the environment
        numba.config.CACHE_DIR = str(directory)


def use_writable_build_directory(curriculum: Path) -> None:
    """Before a curriculum is built: a build directory that can be written (compiler/build.py's, else one of
    curricdsl's own, with a note). A CURRICC_BUILD_DIR that cannot be written is the user's to change."""
    from curricdsl.compiler.build import build_root

    given = os.environ.get("CURRICC_BUILD_DIR")
    directory = build_root(Path(curriculum))
    why = problem(directory)
    if why is None:
        return
    if given:
        raise UsageError(f"CURRICC_BUILD_DIR={given}: cannot write the build directory ({why})",
                         hint="point CURRICC_BUILD_DIR at a writable directory, or unset it")
    fallback = own_directory("build")
    if fallback is None:
        raise UsageError(f"{directory}: cannot write the build directory ({why})",
                         hint="set CURRICC_BUILD_DIR to a writable directory")
    _notes.append(f"the build directories beside {curriculum} and in {directory.parent.parent} cannot be "
                  f"written ({why}): generated modules are kept in {fallback} (set CURRICC_BUILD_DIR to choose)")
    os.environ["CURRICC_BUILD_DIR"] = str(fallback)
