"""Shared test helpers: small worlds and episode batches."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

REGEN = os.environ.get("CURRICDSL_REGEN") == "1"  # rewrite golden files instead of comparing


def run_cli(*args: str, cwd=None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run `curricc ARGS` as a subprocess (the installed entry point's module), capturing text output."""
    return subprocess.run(
        [sys.executable, "-m", "curricdsl", *args], capture_output=True, text=True, cwd=cwd, timeout=timeout
    )


@pytest.fixture
def cli():
    return run_cli
