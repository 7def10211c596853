"""Golden generated modules of the shipped curricula: reviewed like code, regenerated with CURRICDSL_REGEN=1."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import REGEN
from curricdsl.compiler import generate

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "compiled"
CURRICULA = sorted((ROOT / "curricula").glob("*.curric"))


@pytest.mark.parametrize("path", CURRICULA, ids=[p.stem for p in CURRICULA])
def test_generated_module_matches_golden(path):
    code = generate(path.read_bytes(), f"curricula/{path.name}").code
    golden = GOLDEN / f"{path.stem}.py"
    if REGEN:
        GOLDEN.mkdir(parents=True, exist_ok=True)
        golden.write_text(code, encoding="utf-8")
    assert golden.exists(), f"no golden for {path.name}: run with CURRICDSL_REGEN=1 and review the file"
    assert code == golden.read_text(encoding="utf-8"), (
        f"the module generated from {path.name} changed: review `git diff` after CURRICDSL_REGEN=1")


def test_every_golden_has_its_curriculum():
    stems = {p.stem for p in CURRICULA}
    assert {p.stem for p in GOLDEN.glob("*.py")} <= stems
