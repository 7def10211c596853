"""A summative hierarchy of one skill never switches skill, so it has no hand-over to judge: the hand-over
diagnosis called that a fault ("the first skill never handed over to driving") and the report's verdict
counted it."""

from __future__ import annotations

import json

from conftest import ROOT
from curricdsl.cli import main

TUTORIAL = (ROOT / "curricula" / "tutorial.curric").read_text(encoding="utf-8")
TINY = ("    learner spann_r population 20 generations 30 parents 6 runs 2\n",
        "    learner spann_r population 8 generations 1 parents 3 runs 1\n")


def test_a_hierarchy_of_one_skill_has_no_hand_over_fault(tmp_path):
    assert TINY[0] in TUTORIAL
    path = tmp_path / "one.curric"
    path.write_text(TUTORIAL.replace(*TINY).replace("steps 400", "steps 50")
                    + "\nsummative on drive_env:\n    hierarchy: driving\n", encoding="utf-8")
    out = tmp_path / "eval"
    assert main(["evaluate", str(path), "--preset", "smoke", "--out", str(out), "-q"]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    rows = {d["row"] for d in summary["diagnoses"]}
    assert "summative/hierarchy" in rows  # the hierarchy was diagnosed, by the other diagnoses
    hand = [d for d in summary["diagnoses"] if d["name"] == "hand_over"]
    assert hand == [], hand
