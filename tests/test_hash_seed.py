"""What the tool prints and writes does not depend on the process's string hashing (PYTHONHASHSEED): a set's
order changes with it from process to process, and an evaluation's rows run in many processes. (The report's
is checked in test_report.py, on a built evaluation.)"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _curricc(seed: str, command: str, *args: str) -> str:
    done = subprocess.run([sys.executable, "-m", "curricdsl", command, "--colour", "never", *args], capture_output=True,
                          text=True, cwd=ROOT, env=os.environ | {"PYTHONHASHSEED": seed})
    return done.stdout + done.stderr


def test_the_compiled_module_is_the_same_whatever_the_hashing():
    out = [_curricc(seed, "compile", "curricula/shepherding.curric") for seed in ("1", "2")]
    assert "def reward_drive" in out[0]
    assert out[0] == out[1]


def test_the_diagnostics_are_the_same_whatever_the_hashing():
    cases = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "tests" / "golden" / "diagnostics").glob("*.curric"))
    out = [_curricc(seed, "check", *cases) for seed in ("1", "2")]
    assert "E001" in out[0] and "E083" in out[0]
    assert out[0] == out[1]
