"""The formative diagnoses: each fires on a constructed run with its fault and stays silent on one without it;
the evidence helpers against hand-computed values; the exact Fisher test against known values and enumeration."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from curricdsl.diagnose import BY_NAME, DIAGNOSES, diagnose
from curricdsl.diagnose.evidence import HandOver, Recorded, RowEvidence, RunEvidence, Starts
from curricdsl.diagnose.standing_still import still_span
from curricdsl.evaluate.stats import fisher_exact, wilson

E, T = 10, 100


def run(seed=1, passed=None, steps=None, travel=0.8, engaged=0.5, gap=2.0, paid=None, total=None, **kw) -> RunEvidence:
    """A run of E held-out episodes of at most T steps, every figure settable."""
    full = lambda x, dtype=float: np.full(E, x, dtype=dtype) if np.isscalar(x) else np.asarray(x, dtype=dtype)  # noqa: E731
    passed = full(False, bool) if passed is None else full(passed, bool)
    steps = np.where(passed, T // 2, T) if steps is None else full(steps, int)
    paid = np.ones((E, 2), dtype=int) if paid is None else np.asarray(paid)
    total = np.ones((E, 2)) if total is None else np.asarray(total, dtype=float)
    return RunEvidence(seed=seed, passed=passed, steps=steps, limit=T, travel=full(travel), engaged=full(engaged),
                       gap=full(gap), rule_paid=paid, rule_total=total, **kw)


def row(*runs, kind="formative", rules=("done", "push"), completion=(True, False), **kw) -> RowEvidence:
    return RowEvidence(key=f"{kind}/x", kind=kind, label="x", required_pass_rate=0.5, rules=tuple(rules),
                       completion=np.array(completion, dtype=bool), runs=tuple(runs), **kw)


def finding(name: str, evidence: RowEvidence):
    found = BY_NAME[name].check(evidence)
    assert found is not None, f"{name} does not apply"
    assert found.name == name and found.row == evidence.key
    assert found.as_json()["verdict"] == found.verdict
    return found


def assert_fires(found):
    assert found.fault, found.finding
    assert found.revision, "a fault suggests a revision"
    assert found.evidence, "a fault shows its evidence"


# ---------------------------------------------------------------- farming


def test_farming_fires_when_a_completion_reward_is_paid_again_and_again():
    paid = np.array([[4, 300]] * E)  # `done` paid 4 times in every episode
    total = np.array([[400.0, 30.0]] * E)
    found = finding("farming", row(run(paid=paid, total=total)))
    assert_fires(found)
    assert found.value == 1.0 and "`done`" in found.finding and "4.0 times" in found.finding


def test_farming_is_silent_when_the_bonus_is_paid_once_or_the_rule_is_not_a_completion_reward():
    once = np.array([[1, 300]] * E)
    assert not finding("farming", row(run(paid=once))).fault
    often = np.array([[4, 300]] * E)
    assert not finding("farming", row(run(paid=often), completion=(False, False))).fault
    # a quarter of the episodes is the threshold: 2 of 10 farming is below it
    some = np.array([[3, 1]] * 2 + [[1, 1]] * 8)
    found = finding("farming", row(run(paid=some)))
    assert found.value == pytest.approx(0.2) and not found.fault
    assert BY_NAME["farming"].check(row(run(), kind="hierarchy", rules=(), completion=(), trained=False)) is None


# ---------------------------------------------------------------- standing still


def test_standing_still_fires_on_a_shepherd_that_hardly_moves_and_names_the_rules_that_pay_it():
    recorded = Recorded(np.array([0, 5, 10, 19]), np.zeros(4), np.zeros(4), np.zeros(4),
                        travel=np.array([0.5, 0.01, 0.0, 0.02]))
    total = np.array([[0.0, 50.0]] * E)
    found = finding("standing_still", row(run(travel=0.01, recorded=recorded, total=total), run(seed=2)))
    assert_fires(found)
    assert found.value == 0.5
    assert "from generation 5 to 19" in found.finding and "`push` (100%)" in found.finding


def test_standing_still_fires_on_a_shepherd_that_never_engages_and_is_silent_on_a_busy_one():
    assert_fires(finding("standing_still", row(run(travel=0.9, engaged=0.0))))
    busy = finding("standing_still", row(run(travel=0.9, engaged=0.6), run(seed=2, travel=0.5, engaged=0.2)))
    assert not busy.fault and busy.value == 0
    # one still run in five is under the quarter
    runs = [run(seed=s) for s in range(1, 5)] + [run(seed=5, travel=0.0)]
    assert not finding("standing_still", row(*runs)).fault
    # a shepherd that passes without moving far has done its job
    assert not finding("standing_still", row(run(travel=0.01, passed=True))).fault
    assert BY_NAME["standing_still"].check(row(run(), kind="expert")) is None


def test_still_span_is_the_longest_run_of_still_generations():
    gens = np.array([0, 10, 20, 30, 40, 50])
    assert still_span(gens, np.array([0.5, 0.0, 0.5, 0.0, 0.0, 0.0])) == (30, 50)
    assert still_span(gens, np.array([0.0, 0.0, 0.5, 0.0, 0.5, 0.5])) == (0, 10)
    assert still_span(gens, np.full(6, 0.5)) is None


# ---------------------------------------------------------------- hovering


def test_hovering_fires_on_episodes_that_time_out_next_to_the_target():
    assert_fires(finding("hovering", row(run(gap=0.3))))
    passed_near = finding("hovering", row(run(gap=0.3, passed=True)))
    assert not passed_near.fault and passed_near.value == 0
    far = finding("hovering", row(run(gap=5.0)))
    assert not far.fault
    early = finding("hovering", row(run(gap=0.3, steps=T - 1)))  # stopped before the limit: not hovering
    assert not early.fault
    assert BY_NAME["hovering"].check(row(run(gap=np.nan))) is None  # a criterion with no distance


# ---------------------------------------------------------------- one rule dominating


def test_a_dominant_rule_fires_only_while_the_criterion_stays_false():
    total = np.array([[90.0, 10.0]] * E)
    found = finding("dominant_rule", row(run(total=total)))
    assert_fires(found)
    assert found.value == pytest.approx(0.9) and "`done`" in found.finding
    assert not finding("dominant_rule", row(run(total=total, passed=True))).fault  # it passes: nothing wrong
    balanced = np.array([[60.0, 40.0]] * E)
    assert not finding("dominant_rule", row(run(total=balanced))).fault
    # a punishment is not an earning: only net positive totals count
    punished = np.array([[-500.0, 10.0], [0.0, 10.0]] * (E // 2))
    assert finding("dominant_rule", row(run(total=punished), rules=("cost", "push"))).value == 1.0


# ---------------------------------------------------------------- the hand-over


def _hand(distance, angle, handed=True):
    handed = np.full(E, handed)
    rel = np.stack([np.asarray(distance, float) * np.cos(np.radians(angle)),
                    np.asarray(distance, float) * np.sin(np.radians(angle))], axis=-1) * np.ones((E, 2))
    return HandOver("driving", handed, np.full(E, float(distance)), np.full(E, float(angle)), rel)


STARTS = Starts("driving", np.array([20.0, 30.0, 40.0]), np.array([0.0, 10.0, 15.0]), np.zeros((3, 2)))


def test_the_hand_over_fires_when_the_switch_leaves_the_next_skill_where_it_never_trained():
    found = finding("hand_over", row(run(hand_over=_hand(60, 100)), kind="hierarchy", rules=(), completion=(),
                                     starts=STARTS, trained=False))
    assert_fires(found)
    assert found.value == 0 and "60 from the GCM" in found.finding and "100 degrees" in found.finding
    inside = finding("hand_over", row(run(hand_over=_hand(30, 5)), kind="hierarchy", rules=(), completion=(),
                                      starts=STARTS, trained=False))
    assert not inside.fault and inside.value == 1


def test_the_hand_over_fires_when_the_first_skill_never_hands_over():
    found = finding("hand_over", row(run(hand_over=_hand(30, 5, handed=False)), kind="hierarchy", rules=(),
                                     completion=(), starts=STARTS, trained=False))
    assert_fires(found)
    assert "never handed over" in found.finding


# ---------------------------------------------------------------- diversity


def _history(distinct: int, mutation: float, generations: int = 40):
    return [{"generation": g, "survivors": 8, "distinct_survivors": distinct, "mutation_mean": mutation,
             "crossover_mean": 0.5} for g in range(generations)]


def test_diversity_fires_on_clones_and_on_collapsed_rates():
    assert_fires(finding("diversity", row(run(history=_history(2, 0.3)))))
    assert_fires(finding("diversity", row(run(history=_history(8, 1e-5)))))
    healthy = finding("diversity", row(run(history=_history(8, 0.3))))
    assert not healthy.fault and healthy.value == 0
    # only the last quarter counts: clones early in the run are not a finding
    early = _history(2, 0.3)[:30] + _history(8, 0.3)[30:]
    assert not finding("diversity", row(run(history=early))).fault


# ---------------------------------------------------------------- over-fitting


def _recorded(held, fitness):
    g = len(held)
    return Recorded(np.arange(g) * 10, np.asarray(fitness, float), np.ones(g), np.asarray(held, float), np.ones(g))


def test_over_fitting_fires_when_training_fitness_rises_as_the_held_out_pass_rate_falls():
    found = finding("over_fitting", row(run(recorded=_recorded([0.2, 0.8, 0.5, 0.3], [1, 2, 3, 4]))))
    assert_fires(found)
    assert found.value == pytest.approx(0.5) and "generation 10" in found.finding
    rising = finding("over_fitting", row(run(recorded=_recorded([0.2, 0.5, 0.8], [1, 2, 3]))))
    assert not rising.fault and rising.value == 0
    # the held-out rate fell but so did the training fitness: not over-fitting
    both = finding("over_fitting", row(run(recorded=_recorded([0.8, 0.2], [5, 1]))))
    assert not both.fault


def test_every_diagnosis_runs_in_declared_order_and_reports_json():
    rows = [row(run(paid=np.array([[4, 1]] * E), total=np.array([[90.0, 1.0]] * E), travel=0.0,
                    history=_history(2, 0.3), recorded=_recorded([0.9, 0.1], [1, 2])))]
    found = diagnose(rows)
    assert [f.name for f in found] == [d.name for d in DIAGNOSES if d.check(rows[0]) is not None]
    assert {f.name for f in found if f.fault} == {"farming", "standing_still", "dominant_rule", "diversity",
                                                   "over_fitting"}
    for f in found:
        data = f.as_json()
        assert set(data) == {"name", "row", "value", "threshold", "verdict", "finding"}
        assert data["verdict"] in ("fault", "ok")


# ---------------------------------------------------------------- evidence from trajectories


def test_travel_and_engagement_from_hand_made_trajectories():
    from curricdsl.evaluate.evidence import engaged, travel
    from sim.vocabulary import FRAME_SIZE, S_FORCE

    shepherd = np.zeros((2, 5, 2))
    shepherd[0, :, 0] = [0, 1.5, 3.0, 4.5, 6.0]  # full speed (delta_s 1.5) for 4 steps
    shepherd[1, :, 0] = [0, 0.15, 0.15, 0.15, 99]  # 0.15 in 3 steps; the row past its last step is ignored
    assert travel(shepherd, np.array([4, 3]), 1.5) == pytest.approx([1.0, 0.15 / 4.5])
    frames = np.zeros((2, 5, FRAME_SIZE))
    frames[0, 1:3, S_FORCE] = 1.0
    frames[1, 0, S_FORCE] = 1.0  # the start is not a step
    assert engaged(frames, np.array([4, 3])) == pytest.approx([0.5, 0.0])


def test_the_criterion_gap_reads_the_pass_test_as_distances_past_bounds():
    from curricdsl.compiler import ir
    from curricdsl.evaluate.evidence import criterion_gap
    from sim.vocabulary import FRAME_SIZE, slot

    frame = np.zeros(FRAME_SIZE)
    frame[slot("furthest_dist")], frame[slot("f_N")] = 30.0, 20.0
    frame[slot("goal_radius")] = 10.0
    frame[slot("gcm")], frame[slot("gcm") + 1] = 15.0, 0.0
    collected = ir.cmp("<=", ir.read("furthest_dist", ir.CUR), ir.read("f_N", ir.CUR))
    at_goal = ir.cmp("<=", ir.call("dist", (ir.read("gcm", ir.CUR), ir.read("goal", ir.CUR))),
                     ir.read("goal_radius", ir.CUR))
    assert criterion_gap(collected, frame, frame) == pytest.approx(0.5)
    assert criterion_gap(at_goal, frame, frame) == pytest.approx(0.5)
    assert criterion_gap(ir.logic("and", collected, at_goal), frame, frame) == pytest.approx(0.5)
    scattered = ir.cmp(">", ir.read("furthest_dist", ir.CUR), ir.read("f_N", ir.CUR))
    assert criterion_gap(scattered, frame, frame) == 0.0
    assert criterion_gap(ir.logic("or", collected, scattered), frame, frame) == 0.0
    flipped = ir.cmp(">=", ir.constant(20.0, ir.SCALAR), ir.read("furthest_dist", ir.CUR))
    assert criterion_gap(flipped, frame, frame) == pytest.approx(0.5)
    assert math.isnan(criterion_gap(ir.cmp("==", ir.read("t", ir.CUR), ir.read("T", ir.CUR)), frame, frame))


def test_the_flock_frame_measures_the_shepherd_from_behind_the_flock():
    from curricdsl.evaluate.hand_overs import flock_frame

    goal, gcm = np.array([0.0, 0.0]), np.array([100.0, 0.0])
    d, a, rel = flock_frame(np.array([130.0, 0.0]), gcm, goal)
    assert (d, a) == (30.0, 0.0) and rel == pytest.approx([30.0, 0.0])
    d, a, rel = flock_frame(np.array([100.0, 20.0]), gcm, goal)
    assert (d, a) == (20.0, pytest.approx(90.0)) and rel == pytest.approx([0.0, 20.0])
    assert flock_frame(np.array([80.0, 0.0]), gcm, goal)[1] == pytest.approx(180.0)


def test_completion_rewards_are_the_rules_that_pay_only_as_a_criterion_first_holds():
    from curricdsl.evaluate.rule_rewards import Completion

    frames = np.zeros((7, 1))
    frames[3:5, 0] = 1.0  # the criterion (frame value > 0.5) turns true at step 3, false at 5
    frames[6, 0] = 1.0  # and true again at step 6
    passes = [lambda f: f[0] > 0.5]
    per_step = np.zeros((6, 3))  # steps 1..6
    per_step[[2, 5], 0] = 100.0  # pays at steps 3 and 6: each time the criterion turns true
    per_step[[2, 3], 1] = 1.0  # pays at step 4 too, where it was already true
    c = Completion(passes, 3)
    c.see(per_step, frames)
    assert list(c.rules) == [True, False, False]  # the third never paid: no evidence


# ---------------------------------------------------------------- statistics


@pytest.mark.parametrize("a, n, b, m, p", [
    (3, 4, 1, 4, 0.4857142857142857),  # Fisher's tea-tasting table
    (3, 10, 1, 10, 0.5820433436532507),  # docs/results/README.md: 0.58
    (2, 10, 0, 10, 0.47368421052631576),  # and 0.47
    (6, 8, 1, 5, 0.10256410256410256),  # scipy.stats.fisher_exact's example table [[6, 2], [1, 4]]
    (1, 10, 11, 14, 0.0027594561852200836),  # and [[1, 9], [11, 3]]
    (0, 0, 0, 0, 1.0),
])
def test_fisher_exact_matches_known_values(a, n, b, m, p):
    assert fisher_exact(a, n, b, m) == pytest.approx(p, rel=1e-12)


def _enumerated(a, n, b, m) -> float:
    """The two-sided p by enumerating every table with the same margins, in exact fractions."""
    k, total = a + b, n + m
    prob = {x: Fraction(math.comb(n, x) * math.comb(m, k - x), math.comb(total, k))
            for x in range(max(0, k - m), min(k, n) + 1)}
    return float(sum(p for p in prob.values() if p <= prob[a]))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 25), st.integers(0, 25), st.data())
def test_fisher_exact_equals_enumeration_and_is_symmetric(n, m, data):
    a, b = data.draw(st.integers(0, n)), data.draw(st.integers(0, m))
    p = fisher_exact(a, n, b, m)
    assert p == pytest.approx(_enumerated(a, n, b, m), rel=1e-12)
    assert 0 < p <= 1
    assert p == pytest.approx(fisher_exact(b, m, a, n), rel=1e-12)  # the groups swapped
    assert p == pytest.approx(fisher_exact(n - a, n, m - b, m), rel=1e-12)  # failures for successes


@given(st.integers(1, 60), st.data())
def test_wilson_holds_the_rate(n, data):
    k = data.draw(st.integers(0, n))
    lo, hi = wilson(k, n)
    assert 0 <= lo <= k / n <= hi <= 1


# ---------------------------------------------------------------- the thresholds, against plain loops


@settings(max_examples=80, deadline=None)
@given(st.lists(st.lists(st.integers(0, 4), min_size=3, max_size=3), min_size=1, max_size=12),
       st.lists(st.booleans(), min_size=3, max_size=3))
def test_farming_fires_exactly_when_a_quarter_of_the_episodes_repeat_a_completion_reward(paid, completion):
    from curricdsl.diagnose.farming import SHARE

    paid = np.array(paid)
    evidence = RowEvidence(key="formative/x", kind="formative", label="x", required_pass_rate=0.5,
                           rules=("a", "b", "c"), completion=np.array(completion),
                           runs=(RunEvidence(1, np.zeros(len(paid), bool), np.full(len(paid), T), T,
                                             np.ones(len(paid)), np.ones(len(paid)), np.ones(len(paid)), paid,
                                             np.ones(paid.shape)),))
    found = BY_NAME["farming"].check(evidence)
    repeated = [any(p[k] >= 2 for k in range(3) if completion[k]) for p in paid.tolist()]
    assert found.value == pytest.approx(sum(repeated) / len(repeated))
    assert found.fault == (any(completion) and sum(repeated) / len(repeated) >= SHARE)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.sampled_from([T - 1, T]), st.floats(0, 5)), min_size=1, max_size=15))
def test_hovering_counts_exactly_the_timed_out_episodes_near_the_target(episodes):
    from curricdsl.diagnose.hovering import GAP, SHARE

    passed, steps, gap = (np.array(x) for x in zip(*episodes))
    found = finding("hovering", row(run(passed=passed, steps=steps, gap=gap)))
    hovering = [not p and s >= T and g <= GAP for p, s, g in episodes]
    assert found.value == pytest.approx(sum(hovering) / len(hovering))
    assert found.fault == (sum(hovering) / len(hovering) >= SHARE)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 100), st.floats(0, 180)), min_size=1, max_size=20),
       st.lists(st.tuples(st.floats(0, 100), st.floats(0, 180)), min_size=1, max_size=8))
def test_hand_over_coverage_is_the_share_inside_the_starts_range(states, starts):
    from curricdsl.diagnose.hand_over import COVERAGE, covered

    d, a = (np.array(x) for x in zip(*states))
    sd, sa = (np.array(x) for x in zip(*starts))
    box = Starts("driving", sd, sa, np.zeros((len(sd), 2)))
    inside = [min(sd) <= x <= max(sd) and min(sa) <= y <= max(sa) for x, y in states]
    assert list(covered(d, a, box)) == inside
    hand = HandOver("driving", np.ones(len(d), bool), d, a, np.zeros((len(d), 2)))
    evidence = RowEvidence(key="summative/hierarchy", kind="hierarchy", label="h", required_pass_rate=0.5,
                           runs=(RunEvidence(1, np.zeros(len(d), bool), np.full(len(d), T), T, np.ones(len(d)),
                                             np.ones(len(d)), np.ones(len(d)), np.zeros((len(d), 0), int),
                                             np.zeros((len(d), 0)), hand_over=hand),), starts=box, trained=False)
    found = BY_NAME["hand_over"].check(evidence)
    assert found.value == pytest.approx(sum(inside) / len(inside))
    assert found.fault == (sum(inside) / len(inside) < COVERAGE)


def _trained_to(train_pass_rate: float, generations: int = 5):
    return [{"generation": g, "best_train_pass_rate": train_pass_rate} for g in range(generations)]


def test_memorised_fires_when_the_training_starts_pass_and_the_held_out_ones_do_not():
    # the shape of a stage that `until 0.85` ended: 8 of 8 training starts passed, 2 of 10 held out
    stopped = run(passed=np.array([True] * 2 + [False] * 8), history=_trained_to(1.0, 11))
    found = finding("memorised", row(stopped))
    assert_fires(found)
    assert found.value == pytest.approx(0.8) and "after 11 generations" in found.finding
    general = run(passed=np.array([True] * 9 + [False]), history=_trained_to(1.0))
    assert not finding("memorised", row(general)).fault
    # a run whose history has no training pass rate is not judged
    assert BY_NAME["memorised"].check(row(run(history=[{"generation": 0}]))) is None
