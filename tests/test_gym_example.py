"""docs/gym.md's CMA-ES example, run as it is written there with a budget of 2 generations."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("cma")

ROOT = Path(__file__).resolve().parents[1]
BUDGET = "iterations, popsize, episodes = 120, 8, 4"


def example() -> str:
    text = (ROOT / "docs" / "gym.md").read_text(encoding="utf-8")
    section = text[text.index("## Example: CMA-ES"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_cma_example_trains_and_reports(tmp_path):
    code = example()
    assert BUDGET in code, "the example's budget line changed: update this test"
    script = tmp_path / "example.py"
    script.write_text(code.replace(BUDGET, "iterations, popsize, episodes = 2, 8, 4"), encoding="utf-8")
    result = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    line = result.stdout.strip().splitlines()[-1]
    assert re.fullmatch(r"mean policy on 4 new episodes: return -?\d+, pass rate [01]\.\d\d", line), line
