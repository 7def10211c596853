"""The build directory: generated modules keyed by the hash of their text, written atomically, imported by path.

A module's name and file are `curric_<curriculum>_<sha256(text)[:16]>`, so a changed curriculum (or a changed
compiler) gives a new file and a stale build is never imported; an unchanged one keeps its file, its
timestamp and so numba's on-disk cache across processes. Where: $CURRICC_BUILD_DIR if set, else
`.curricc/build/` beside the curriculum, else (not writable) $XDG_CACHE_HOME/curricdsl/build.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType


def build_root(source_path: Path) -> Path:
    """The directory that holds the generated modules of a curriculum."""
    env = os.environ.get("CURRICC_BUILD_DIR")
    if env:
        return Path(env)
    beside = source_path.resolve().parent / ".curricc" / "build"
    try:
        beside.mkdir(parents=True, exist_ok=True)
        if os.access(beside, os.W_OK):
            return beside
    except OSError:
        pass
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "curricdsl" / "build"


def module_name(curriculum_name: str, code: str) -> str:
    return f"curric_{curriculum_name}_{hashlib.sha256(code.encode('utf-8')).hexdigest()[:16]}"


def write(code: str, name: str, root: Path) -> Path:
    """The module's file under root, written only when missing or different (atomic replace)."""
    root.mkdir(parents=True, exist_ok=True)
    path = root / f"{name}.py"
    data = code.encode("utf-8")
    try:
        if path.read_bytes() == data:
            return path
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=root)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load(name: str, path: Path) -> ModuleType:
    """Import the module at path under name (once per process: the name is a content hash)."""
    found = sys.modules.get(name)
    if found is not None and getattr(found, "__file__", None) == str(path):
        return found
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import the generated module {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module
