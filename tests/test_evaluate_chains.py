"""Chains of stages and hand-over starts in an evaluation: run k starts from run k, the hand-over episodes take
training seeds only, fingerprints chain, and a skill that never hands over fails clearly."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ROOT
from curricdsl.learn.problem import HELD_OUT_OFFSET, SEED_STRIDE

CHAIN = ROOT / "tests" / "data" / "chain.curric"
RUNS = 2  # seeds 0 and 1 (chain.curric's strategy has no seed)
QUIET = dict(log=lambda *a, **k: None)


pytestmark = pytest.mark.slow  # trains or evaluates: started first (conftest)


@pytest.fixture(scope="module")
def chain_evaluation(tmp_path_factory):
    """chain.curric at the smoke preset with two runs, recording what each training run started from and every
    source seed the hand-over starts tried."""
    from curricdsl.evaluate import hand_over, runs
    from curricdsl.evaluate.evaluation import evaluate

    started, tried = [], []
    train, hand_overs = runs.train, hand_over.HandOverStarts._hand_overs

    def recording_train(prob, settings, out, resume, start):
        started.append((str(out), None if start is None else np.array(start)))
        return train(prob, settings, out=out, resume=resume, start=start)

    def recording_hand_overs(self, seeds):
        tried.append((self.seed, np.array(seeds)))
        return hand_overs(self, seeds)

    mp = pytest.MonkeyPatch()
    mp.setattr(runs, "train", recording_train)
    mp.setattr(hand_over.HandOverStarts, "_hand_overs", recording_hand_overs)
    try:
        out = tmp_path_factory.mktemp("chain") / "chain"
        summary = evaluate(CHAIN, out, preset="smoke", runs=RUNS, **QUIET)
    finally:
        mp.undo()
    return out, summary, started, tried


def test_a_stage_starts_from_the_final_population_of_the_same_run(chain_evaluation):
    from curricdsl.learn.runstore import RunStore

    out, summary, started, _ = chain_evaluation
    rows = {r["key"]: r for r in summary["rows"]}
    assert rows["formative/drive_after"]["after"] == "formative/drive_behind"
    assert rows["formative/drive_after"]["evaluated_runs"] == RUNS
    starts = {path: start for path, start in started}
    for seed in range(RUNS):
        begun = starts[str(out / "formative" / "drive_after" / f"seed-{seed}")]
        before = RunStore(out / "formative" / "drive_behind" / f"seed-{seed}").read_npz("population.npz")["params"]
        assert begun is not None and np.array_equal(begun, before)
        other = RunStore(out / "formative" / "drive_behind" / f"seed-{1 - seed}").read_npz("population.npz")
        assert not np.array_equal(begun, other["params"])  # run k from run k, not from another run
    assert starts[str(out / "formative" / "drive_behind" / "seed-0")] is None  # the chain's first stage: random


def test_hand_over_episodes_use_training_seeds_only_in_training(chain_evaluation):
    """Every source seed a hand-over tried lies in its run's training block or in its held-out block, and the
    training tries meet no held-out seed of any run (nor the held-out tries any training seed)."""
    out, summary, _, tried = chain_evaluation
    assert tried, "no hand-over start was made"
    held_out = {s: set(range(s * SEED_STRIDE + HELD_OUT_OFFSET, s * SEED_STRIDE + HELD_OUT_OFFSET + 10_000))
                for s in range(RUNS)}
    every_held_out = set().union(*held_out.values())
    kinds = set()
    for seed, seeds in tried:
        first = int(seeds[0])
        if first < seed * SEED_STRIDE + HELD_OUT_OFFSET:  # a training call
            kinds.add("training")
            assert seed * SEED_STRIDE <= first and int(seeds[-1]) < seed * SEED_STRIDE + HELD_OUT_OFFSET
            assert not set(seeds.tolist()) & every_held_out
        else:
            kinds.add("held out")
            assert set(seeds.tolist()) <= held_out[seed]
    assert kinds == {"training", "held out"}
    for seed in range(RUNS):
        run = json.loads((out / "formative" / "drive_after" / f"seed-{seed}" / "run.json").read_text())
        record = run["hand_over"]
        assert record["training"]["first_seed"] == seed * SEED_STRIDE
        assert record["held_out"]["first_seed"] == seed * SEED_STRIDE + HELD_OUT_OFFSET
        assert 0 < record["training"]["found"] <= record["training"]["asked"] <= record["training"]["tried"]
        assert record["held_out"]["asked"] == run["held_out"]["episodes"]  # the held-out starts, not a replay's


def test_an_unchanged_chain_is_reused_and_a_changed_stage_retrains_the_later_ones(chain_evaluation, tmp_path):
    from curricdsl.evaluate.evaluation import evaluate

    out, _, _, _ = chain_evaluation
    again = evaluate(CHAIN, tmp_path / "same", preset="smoke", runs=RUNS, reuse=(out,), **QUIET)
    assert {o["status"] for o in again["outcomes"] if o["job"].startswith("formative/")} == {"reused"}

    # drive_env's step limit is drive_behind's alone; drive_after's own line, instruction and assessment stay
    env = "start sheep clustered in disc(100, 100, 5); shepherd at (115, 115)\n    steps 400"
    text = CHAIN.read_text().replace(env, env.replace("400", "399"))
    assert text != CHAIN.read_text()
    changed = tmp_path / "chain.curric"
    changed.write_text(text)
    revised = evaluate(changed, tmp_path / "changed", preset="smoke", runs=RUNS, reuse=(out,), **QUIET)
    status = {o["job"].split(" ")[0]: o["status"] for o in revised["outcomes"] if o["job"].startswith("formative/")}
    assert status["formative/collect"] == "reused"
    assert status["formative/drive_behind"] == "finished"
    assert status["formative/drive_after"] == "finished"  # it starts from the changed stage


def test_a_skill_that_never_hands_over_fails_its_runs_by_name(tmp_path):
    from curricdsl.evaluate.evaluation import evaluate

    text = CHAIN.read_text().replace("hierarchy: collecting when furthest_dist > f_N else driving",
                                     "hierarchy: collecting when furthest_dist >= 0 else driving")
    assert "furthest_dist >= 0" in text
    never = tmp_path / "never.curric"
    never.write_text(text)
    summary = evaluate(never, tmp_path / "never", preset="smoke", runs=1, formative=True, summative=False, **QUIET)
    failed = [o for o in summary["outcomes"] if o["job"].startswith("formative/drive_after")]
    assert failed and failed[0]["status"] == "failed"
    assert "collecting never handed over to driving in run 0" in failed[0]["error"]
    rows = {r["key"]: r for r in summary["rows"]}
    assert rows["formative/drive_after"]["evaluated_runs"] == 0
    assert rows["formative/collect"]["evaluated_runs"] == 1  # the rest of the evaluation went on
