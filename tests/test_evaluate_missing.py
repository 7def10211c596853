"""A summative comparison of one seed whose hierarchy (or concurrent, or baseline) network did not train still
judges the variants that need no such network: the expert needs none. It failed as a whole, so one failed
hand-over stage left the expert, concurrent and baseline rows unevaluated, with a RuntimeError's name."""

from __future__ import annotations

import json

import pytest

from conftest import ROOT
from curricdsl.evaluate.plan import Job
from curricdsl.evaluate.runs import run_job

CHAIN = str(ROOT / "tests" / "data" / "chain.curric")


@pytest.fixture(scope="module")
def untrained(tmp_path_factory):
    """An evaluation directory where nothing trained, and its summative job's outcome."""
    out = tmp_path_factory.mktemp("untrained")
    job = Job("summative", CHAIN, str(out), 1, held_out=2)
    return out, job, run_job(job)


def test_the_variants_with_their_networks_are_judged_and_the_rest_said(untrained):
    out, _, outcome = untrained
    stored = json.loads((out / "summative" / "seed-1.json").read_text())
    assert set(stored["variants"]) == {"expert"} and stored["variants"]["expert"]["episodes"] == 2
    assert set(stored["missing"]) == {"hierarchy", "concurrent"}
    assert "has no trained network" in stored["missing"]["hierarchy"]
    assert outcome["status"] == "failed"
    assert "RuntimeError" not in outcome["error"] and "judged without it: expert" in outcome["error"]

    job = untrained[1]
    assert run_job(job)["status"] == "failed"  # done again, not "skipped": its networks may have trained since


def test_a_missing_network_is_said_in_the_user_s_words():
    from curricdsl.errors import said
    from curricdsl.evaluate.replay import MissingNetwork

    assert said(MissingNetwork("formative/drive seed 1 has no trained network")) == \
        "formative/drive seed 1 has no trained network"
    assert said(KeyError("x")) == "KeyError: 'x'"  # an unexpected error keeps its type's name
