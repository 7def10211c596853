"""Golden AST dumps of the shipped curricula (spans aside): a change of the AST contract shows here first.
CURRICDSL_REGEN=1 rewrites them."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from curricdsl.syntax import parse
from curricdsl.syntax.ast import to_data

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "curricula").glob("*.curric"))
GOLDEN = ROOT / "tests" / "golden" / "ast"


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_ast_dump(path):
    dump = json.dumps(to_data(parse(path.read_text(encoding="utf-8"), path.name)), indent=1, sort_keys=True) + "\n"
    golden = GOLDEN / f"{path.stem}.json"
    if os.environ.get("CURRICDSL_REGEN") == "1":
        golden.write_text(dump, encoding="utf-8")
    assert golden.exists(), f"no golden AST for {path.name}: run CURRICDSL_REGEN=1 pytest {__file__}"
    assert dump == golden.read_text(encoding="utf-8")


def test_dump_has_one_entry_per_section():
    data = to_data(parse((ROOT / "curricula" / "shepherding.curric").read_text(encoding="utf-8")))
    for field in ("goal", "analysis", "entry", "objectives", "assessments", "strategy", "consts", "defs",
                  "instructions", "formative", "revisions", "summative"):
        assert data[field], field
