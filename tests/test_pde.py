"""PDE: survivor selection, reproduction operators, the diversity guard, determinism, and ZDT1 progress."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit
from pydantic import ValidationError

from curricdsl.bench.pde import true_front, zdt1
from curricdsl.learn import network as nw
from curricdsl.learn import operators as op
from curricdsl.learn import pde
from curricdsl.learn.operators import Genome
from curricdsl.learn.pareto import dominates, fronts, hypervolume_2d, igd, nondominated_ranks
from sim import WorldSettings
from sim.criteria import never
from sim.kernel_types import OBSERVE_SIG, REWARD_SIG
from sim.rollout import rollout
from sim.starts import default_starts, draw_episodes
from sim.vocabulary import S_FURTHEST, S_GCM, S_GOAL, S_L, S_SHEPHERD


def _state(genome, **kw):
    s = pde.PDESettings(**kw)
    return pde.init(np.random.default_rng(0), genome, s)


# ---------------------------------------------------------------- settings and the ask/tell flow


def test_settings_are_validated_and_frozen():
    with pytest.raises(ValidationError):
        pde.PDESettings(population=10, parents=10)
    with pytest.raises(ValidationError):
        pde.PDESettings(parents=3, min_survivors=4)
    with pytest.raises(ValidationError):
        pde.PDESettings(step="sometimes")
    s = pde.PDESettings()
    with pytest.raises(ValidationError):
        s.parents = 9
    assert s.model_copy(update={"parents": 9}).parents == 9
    with pytest.raises(ValidationError):
        pde.PDESettings(rate_repair="wrap")
    assert all(f.description for f in pde.PDESettings.model_fields.values())


def test_ask_returns_initial_population_then_survivors_first():
    g = Genome.vector(5)
    rng = np.random.default_rng(1)
    state = pde.init(rng, g, pde.PDESettings(population=20, parents=6))
    pop0 = pde.ask(rng, state)
    assert np.array_equal(pop0, state.population)
    state = pde.tell(state, pop0, zdt1(pop0[:, :5]))
    assert state.generation == 1 and 3 <= state.n_survivors <= 6
    pop1 = pde.ask(rng, state)
    assert pop1.shape == (20, 7)
    assert np.array_equal(pop1[: state.n_survivors], state.survivors)
    with pytest.raises(ValueError):
        pde.tell(state, pop1, np.zeros((19, 2)))
    with pytest.raises(ValueError):
        pde.init(rng, g, pde.PDESettings(population=20, parents=6), population=np.zeros((20, 6)))


# ---------------------------------------------------------------- selection (Algorithm 1, lines 1-7)


def _select(f, parents=8, population=None, **kw):
    f = np.asarray(f, dtype=float)
    n = len(f)
    g = Genome.vector(3)
    pop = population if population is not None else np.random.default_rng(n).random((n, 5))
    s = pde.PDESettings(population=max(n, parents + 1), parents=parents, **kw)
    idx, dropped = pde.select_survivors(pop, f, nondominated_ranks(f), g, s)
    return list(idx), dropped


def test_survivors_are_the_non_dominated_set_when_it_fits():
    rng = np.random.default_rng(2)
    f = rng.random((30, 2))
    ranks = nondominated_ranks(f)
    idx, _ = _select(f, parents=25)
    front0 = list(fronts(ranks)[0])
    if len(front0) >= 3:
        assert idx == front0


def test_small_front_is_topped_up_from_the_next_fronts():
    f = [[0, 0], [1, 1], [2, 2], [3, 3], [4, 4], [1.5, 0.5]]  # fronts: {0}, {1, 5}, {2}, ...
    idx, _ = _select(f)
    assert idx == [0, 1, 5]
    f = [[0, 0], [1, 1], [2, 2], [3, 3]]
    assert _select(f)[0] == [0, 1, 2]


def test_large_front_is_thinned_to_parents_by_crowding():
    t = np.linspace(0, 1, 20)
    f = np.column_stack([t, 1 - t])
    f = np.vstack([f, [[0.5, 0.5001]], f + 1])  # a crowded extra point, and a dominated copy
    idx, _ = _select(f, parents=8)
    assert len(idx) == 8
    assert all(i < 21 for i in idx)  # only front 0
    assert 20 not in idx or 9 not in idx or 10 not in idx  # the crowded trio lost one at least


def test_keep_extremes_spares_the_best_of_each_objective():
    # A is best in objective 0 and the most crowded point (B and C sit close to it)
    f = [[0, 0.5, 0.5], [0.01, 0.49, 0.6], [0.01, 0.6, 0.49], [1, 0, 1], [1, 1, 0]]
    assert 0 not in _select(f, parents=4, keep_extremes=False)[0]
    kept = _select(f, parents=4)[0]
    assert {0, 3, 4} <= set(kept) and len(kept) == 4


def test_topping_up_thins_only_the_last_front():
    f = [[0, 0]] + [[1 + t, 2 - t] for t in np.linspace(0, 1, 12)]
    idx, _ = _select(f, parents=5)
    assert idx[0] == 0 and len(idx) == 5


def test_duplicate_removal_drops_clones_and_can_be_switched_off():
    rng = np.random.default_rng(3)
    base = rng.random((6, 5))
    pop = np.vstack([base, base[:2]])  # rows 6, 7 are clones of 0, 1
    f = np.array([[0, 5], [1, 4], [2, 3], [3, 2], [4, 1], [5, 0], [0, 5], [1, 4]], dtype=float)
    idx, dropped = _select(f, parents=8, population=pop)
    assert idx == [0, 1, 2, 3, 4, 5] and dropped == 2
    idx, dropped = _select(f, parents=8, population=pop, duplicate_removal=False)
    assert idx == list(range(8)) and dropped == 0


def test_clones_are_readmitted_when_fewer_than_three_distinct():
    pop = np.tile(np.random.default_rng(4).random(5), (5, 1))
    f = np.arange(10, dtype=float).reshape(5, 2)
    idx, skipped = _select(f, parents=4, population=pop)
    assert idx == [0, 1, 2] and skipped == 2  # rows 3, 4 stay out


# ---------------------------------------------------------------- reproduction operators


def test_crossover_mask_always_crosses_element_z():
    rng = np.random.default_rng(5)
    mask = op.crossover_mask(rng, np.zeros(200), 7)
    assert np.all(mask.sum(axis=1) == 1)
    assert set(np.flatnonzero(mask)[:50] % 7) != {0}  # z varies
    mask = op.crossover_mask(rng, np.ones(10), 7)
    assert mask.all()
    half = op.crossover_mask(rng, np.full(2000, 0.5), 10)
    assert 0.5 < half.mean() < 0.6  # 0.5 plus the guaranteed element


def test_pick_parents_distinct_and_uniform():
    trio = op.pick_parents(np.random.default_rng(6), 5, 5000)
    assert trio.shape == (5000, 3)
    assert np.all((trio[:, 0] != trio[:, 1]) & (trio[:, 0] != trio[:, 2]) & (trio[:, 1] != trio[:, 2]))
    counts = np.bincount(trio[:, 0], minlength=5)
    assert counts.min() > 900
    with pytest.raises(ValueError):
        op.pick_parents(np.random.default_rng(6), 2, 1)


def test_repairs_bring_values_inside():
    rng = np.random.default_rng(7)
    x = np.array([-0.3, 0.2, 1.0, 1.4, 2.7])
    assert np.array_equal(op.repair_clip(rng, x, 0.0, 1.0), [0.0, 0.2, 1.0, 1.0, 1.0])
    assert np.allclose(op.repair_reflect(rng, x, 0.0, 1.0), [0.3, 0.2, 1.0, 0.6, 0.7])
    r = op.repair_redraw(rng, x, 0.0, 1.0)
    assert np.all((r >= 0) & (r <= 1)) and r[1] == 0.2 and r[2] == 1.0


def _survivors_with_rates(g, n, cr, mr, seed=8):
    s = g.random(np.random.default_rng(seed), n)
    s[:, g.crossover], s[:, g.mutation] = cr, mr
    return s


def test_zero_rates_change_exactly_one_element():
    g = Genome.vector(10, -np.inf, np.inf)
    survivors = _survivors_with_rates(g, 4, 0.0, 0.0)
    settings = pde.PDESettings(population=50, rate_restart=False)
    children = pde.reproduce(np.random.default_rng(9), survivors, 40, g, settings)
    for child in children:
        diff = [(child[:10] != s[:10]).sum() for s in survivors]
        assert min(diff) == 1
    assert np.all(children[:, g.crossover] == 0) and np.all(children[:, g.mutation] == 0)


@pytest.mark.parametrize("step,parallel", [("per_child", True), ("per_element", False)])
def test_step_per_child_moves_along_the_difference_vector(step, parallel):
    g = Genome.vector(6, -np.inf, np.inf)
    survivors = _survivors_with_rates(g, 3, 1.0, 0.0)
    settings = pde.PDESettings(population=50, step=step, rate_restart=False)
    children = pde.reproduce(np.random.default_rng(10), survivors, 30, g, settings)
    perms = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]

    def on_line(child):
        for a1, a2, a3 in perms:
            d, v = child[:6] - survivors[a1, :6], survivors[a2, :6] - survivors[a3, :6]
            s = d @ v / (v @ v)
            if np.allclose(d, s * v, atol=1e-12):
                return True
        return False

    assert all(on_line(c) for c in children) is parallel


def test_children_respect_bounds_switches_and_fixed_entries():
    layout = nw.NetworkLayout(3, 6)
    g = layout.genome()
    rng = np.random.default_rng(11)
    survivors = nw.init_population(rng, layout, 8)
    children = pde.reproduce(rng, survivors, 100, g, pde.PDESettings())
    assert np.all(children[:, 0] == 3) and np.all(children[:, 1] == 6)
    assert set(np.unique(children[:, layout.switches])) <= {0.0, 1.0}
    rates = children[:, [layout.crossover_rate, layout.mutation_rate]]
    assert rates.min() >= 0 and rates.max() <= 1
    bounded = Genome.vector(4)
    s = _survivors_with_rates(bounded, 5, 1.0, 1.0)
    kids = pde.reproduce(rng, s, 200, bounded, pde.PDESettings(rate_restart=False))
    assert kids[:, :4].min() >= 0 and kids[:, :4].max() <= 1
    assert np.any(kids[:, :4] == 0) or np.any(kids[:, :4] == 1)  # clipping happened


def test_a_registered_repair_plugs_in(monkeypatch):
    calls = []

    def to_middle(rng, x, lower, upper):
        calls.append(len(x))
        return np.where((x < lower) | (x > upper), 0.5, x)

    monkeypatch.setitem(op.REPAIRS, "middle", to_middle)
    g = Genome.vector(4)
    s = _survivors_with_rates(g, 5, 1.0, 1.0)
    s[:, g.crossover] = [0.0, 1.0, 0.0, 1.0, 0.5]  # spread rates: some children leave [0, 1]
    kids = pde.reproduce(np.random.default_rng(13), s, 50, g, pde.PDESettings(rate_repair="middle"))
    assert calls == [50, 50]  # crossover and mutation rates
    assert np.any(kids[:, g.crossover] == 0.5)


def test_rate_restart_redraws_collapsed_survivor_rates():
    g = Genome.vector(3)
    s = pde.PDESettings()
    collapsed = _survivors_with_rates(g, 5, 1.0, 0.0)
    out = pde.restart_rates(np.random.default_rng(12), collapsed, g, s)
    assert np.array_equal(out[:, :3], collapsed[:, :3])
    assert np.all(out[:, 3] < 1) and np.all(out[:, 4] > 0)
    healthy = _survivors_with_rates(g, 5, 0.5, 0.2)
    assert pde.restart_rates(np.random.default_rng(12), healthy, g, s) is healthy


# ---------------------------------------------------------------- the diversity guard on a collapsing problem


def _collapse_run(seed: int, guard: bool, generations: int = 100):
    """A SPANN-shaped problem that collapses without the guard: a network genome, objectives a sphere over
    the weights (deterministic, single optimum) and the active hidden units."""
    layout = nw.NetworkLayout(3, 4)
    g = layout.genome()

    def evaluate(pop):
        w = pop[:, g.real]
        return np.column_stack([((w - 0.3) ** 2).sum(axis=1), nw.active_hidden(pop, layout)])

    rng = np.random.default_rng(seed)
    settings = pde.PDESettings(population=20, duplicate_removal=guard, rate_restart=guard)
    state = pde.run(rng, g, evaluate, generations, settings, nw.init_population(rng, layout, 20))
    return state, pde.survivor_diversity(state)


def test_diversity_guard_keeps_survivors_distinct():
    seeds = range(3)
    off = [_collapse_run(s, guard=False) for s in seeds]
    on = [_collapse_run(s, guard=True) for s in seeds]
    # without the guard at least one run ends with clones (the collapse of REFERENCE §4) ...
    assert any(d.distinct < d.survivors and d.distinct <= 2 for _, d in off)
    # ... with it every run's survivors are pairwise distinct after 100 generations, and it keeps improving
    for state, d in on:
        assert d.survivors >= 3 and d.distinct == d.survivors and d.min_distance > 1e-6
    best_off = np.median([st.survivor_objectives[:, 0].min() for st, _ in off])
    best_on = np.median([st.survivor_objectives[:, 0].min() for st, _ in on])
    assert best_on < best_off


# ---------------------------------------------------------------- determinism and progress on ZDT1


def _zdt1_run(seed, generations=40, **kw):
    settings = pde.PDESettings(population=30, **kw)
    rng = np.random.default_rng(seed)
    pops = []

    def evaluate(pop):
        pops.append(pop.copy())
        return zdt1(pop[:, :30])

    state = pde.run(rng, Genome.vector(30), evaluate, generations, settings)
    return state, pops


@pytest.mark.parametrize("step", ["per_child", "per_element"])
def test_same_seed_same_populations_bit_for_bit(step):
    a, pops_a = _zdt1_run(5, 15, step=step)
    b, pops_b = _zdt1_run(5, 15, step=step)
    c, pops_c = _zdt1_run(6, 15, step=step)
    assert all(x.tobytes() == y.tobytes() for x, y in zip(pops_a, pops_b))
    assert a.survivors.tobytes() == b.survivors.tobytes()
    assert not np.array_equal(pops_a[-1], pops_c[-1])


def test_pde_improves_hypervolume_on_zdt1():
    state, pops = _zdt1_run(0, 60)
    ref = (1.1, 8.0)  # a random population lies far above ZDT1's front (g ~ 5.5); this box contains it
    first, last = zdt1(pops[0][:, :30]), state.objectives
    hv0 = hypervolume_2d(first[nondominated_ranks(first) == 0], ref)
    hv1 = hypervolume_2d(last[nondominated_ranks(last) == 0], ref)
    front = true_front("zdt1")
    assert hv1 > hv0 + 2.0  # the attainable maximum is 1.1 * 8 - 1/3 = 8.47
    assert igd(last, front) < 0.5 * igd(first, front)
    nd = last[nondominated_ranks(last) == 0]
    assert all(not dominates(a, b) for a in nd for b in nd)


def test_spann_objectives_minimise_negated_fitness():
    f = pde.spann_objectives(np.array([3.0, -1.0]), np.array([2, 5]))
    assert f.shape == (2, 2) and list(f[:, 0]) == [-3.0, 1.0] and list(f[:, 1]) == [2.0, 5.0]


def test_checkpoint_arrays_resume_bit_for_bit(tmp_path):
    """What a --resume needs from PDE: the state arrays and the Generator's state."""
    g, settings = Genome.vector(30), pde.PDESettings(population=20)
    evaluate = lambda pop: zdt1(pop[:, :30])  # noqa: E731
    rng = np.random.default_rng(7)
    straight = pde.run(rng, g, evaluate, 12, settings)

    rng = np.random.default_rng(7)
    state = pde.run(rng, g, evaluate, 5, settings)
    np.savez(tmp_path / "ckpt.npz", **pde.state_arrays(state))
    saved_rng = rng.bit_generator.state
    rng = np.random.default_rng(0)
    rng.bit_generator.state = saved_rng
    with np.load(tmp_path / "ckpt.npz") as arrays:
        state = pde.state_from_arrays(arrays, g, settings)
    for _ in range(7):
        pop = pde.ask(rng, state)
        state = pde.tell(state, pop, evaluate(pop))
    assert state.generation == straight.generation == 12
    assert state.population.tobytes() == straight.population.tobytes()
    assert state.survivors.tobytes() == straight.survivors.tobytes()


def test_bench_pde_contract_on_a_tiny_budget(capsys):
    """`curricc bench pde`'s module contract (add_arguments, run -> figures; a table unless --json)."""
    import argparse

    from curricdsl.bench import BENCHES
    from curricdsl.bench import pde as bench

    assert "pde" in BENCHES and bench.DESCRIPTION
    parser = argparse.ArgumentParser()
    parser.add_argument("--json", action="store_true")
    bench.add_arguments(parser)
    args = parser.parse_args(["--seeds", "2", "--generations", "3", "--no-nsga2", "--parents", "8",
                              "--step", "per_child"])
    figures = bench.run(args)
    assert set(figures["problems"]) == {"zdt1", "zdt2", "zdt3"}
    row = figures["problems"]["zdt1"]["pde-8-per_child"]
    assert row["igd"] > 0 and row["hv_min"] <= row["hv"] <= row["hv_max"]
    table = capsys.readouterr().out
    assert "zdt3" in table and "pde-8-per_child" in table


# ---------------------------------------------------------------- SPANN-R on the simulator (no compiler)


@njit(OBSERVE_SIG, cache=True)
def observe_paper(frame, obs):
    """The paper's inputs (shepherd-to-GCM, -furthest, -goal, GCM-to-goal) divided by the field size, a bias."""
    L = frame[S_L]
    for k, (a, b) in enumerate(((S_GCM, S_SHEPHERD), (S_FURTHEST, S_SHEPHERD), (S_GOAL, S_SHEPHERD),
                                (S_GOAL, S_GCM))):
        obs[2 * k] = (frame[a] - frame[b]) / L
        obs[2 * k + 1] = (frame[a + 1] - frame[b + 1]) / L
    obs[8] = 1.0


@njit(REWARD_SIG, cache=True)
def approach_gcm(prev, cur):
    """How much closer the shepherd came to the GCM."""
    d0 = math.hypot(prev[S_GCM] - prev[S_SHEPHERD], prev[S_GCM + 1] - prev[S_SHEPHERD + 1])
    d1 = math.hypot(cur[S_GCM] - cur[S_SHEPHERD], cur[S_GCM + 1] - cur[S_SHEPHERD + 1])
    return d0 - d1


def test_spann_networks_learn_to_approach_the_flock_in_the_simulator():
    """The network policy plugs into the sim's batch rollout, and PDE improves it on a hand-written reward."""
    world = WorldSettings(N=5, n=4)
    batch = draw_episodes(world, *default_starts(world), [1, 2], 60)
    layout = nw.NetworkLayout(9, 6)
    rng = np.random.default_rng(0)
    state = pde.init(rng, layout.genome(), pde.PDESettings(population=20), nw.init_population(rng, layout, 20))
    best = []
    for _ in range(25):
        pop = pde.ask(rng, state)
        fit = rollout(world, batch, observe_paper, nw.spann_policy, pop, approach_gcm, never, n_obs=9)
        fit = fit.fitness.mean(axis=1)
        best.append(fit.max())
        state = pde.tell(state, pop, pde.spann_objectives(fit, nw.active_hidden(pop, layout)))
    assert np.all(np.diff(best) >= -1e-9)  # elitist: survivors are re-evaluated on the same starts
    assert best[-1] > best[0] + 5.0  # 60 steps of 1.5 bound the reward by 90
    d = pde.survivor_diversity(state)
    assert d.distinct == d.survivors >= 3


def test_diversity_guard_on_a_driving_task():
    """Driving with the sim's hand-written goal_progress reward (the compiled curriculum's driving skill is
    the loop's test): from a clustered flock, 100 generations. Without the guard the survivors collapse
    into clones; with it they stay distinct."""
    from sim.criteria import goal_progress, goal_reached
    from sim.starts import Clustered, ShepherdInBox

    world = WorldSettings(N=10, n=9)
    batch = draw_episodes(world, Clustered(), ShepherdInBox(box=(90.0, 90.0, 110.0, 110.0)), [1, 2], 200)
    layout = nw.NetworkLayout(9, 10)

    def train(guard):
        rng = np.random.default_rng(3)
        settings = pde.PDESettings(population=30, duplicate_removal=guard, rate_restart=guard)
        state = pde.init(rng, layout.genome(), settings, nw.init_population(rng, layout, 30))
        for _ in range(100):
            pop = pde.ask(rng, state)
            res = rollout(world, batch, observe_paper, nw.spann_policy, pop, goal_progress, goal_reached, n_obs=9)
            objectives = pde.spann_objectives(res.fitness.mean(axis=1), nw.active_hidden(pop, layout))
            state = pde.tell(state, pop, objectives)
        return pde.survivor_diversity(state)

    off, on = train(False), train(True)
    assert off.distinct < off.survivors
    assert on.distinct == on.survivors >= 3 and on.min_distance > pde.PDESettings().duplicate_eps


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 10_000), st.integers(1, 6), st.integers(1, 6),
    st.sampled_from(["per_child", "per_element"]), st.sampled_from(sorted(op.REPAIRS)), st.booleans(),
    st.booleans(),
)
def test_children_invariants_under_every_setting(seed, n_in, hidden, step, repair, child_rates, bounded):
    rng = np.random.default_rng(seed)
    layout = nw.NetworkLayout(n_in, hidden)
    g = layout.genome(weight_limit=2.0 if bounded else None)
    s = pde.PDESettings(population=12, parents=5, step=step, rate_repair=repair, bounds_repair=repair,
                        child_rates=child_rates)
    survivors = nw.init_population(rng, layout, 5)
    survivors[:, g.real] = np.clip(survivors[:, g.real], -2.0, 2.0)
    before = survivors.copy()
    state = pde.PDEState(genome=g, settings=s, generation=1, population=survivors, survivors=survivors)
    pop = pde.ask(rng, state)
    assert np.array_equal(survivors, before)  # ask leaves the state alone
    kids = pop[5:]
    assert kids.shape == (7, layout.size)
    assert np.all(kids[:, 0] == n_in) and np.all(kids[:, 1] == hidden)
    assert set(np.unique(kids[:, layout.switches])) <= {0.0, 1.0}
    rates = kids[:, [layout.crossover_rate, layout.mutation_rate]]
    assert np.all((rates >= 0) & (rates <= 1))
    if bounded:
        assert np.all(np.abs(kids[:, g.real]) <= 2.0)
    assert np.all(np.isfinite(kids))
