"""The SPANN network: the flat layout, the jitted policy against a plain numpy reference, the initial draw."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit, types

from curricdsl.learn.network import (
    NetworkLayout,
    active_hidden,
    init_population,
    policy_batch,
    policy_key,
    spann_policy,
)
from sim.kernel_types import PolicyFn

_vec = types.float64[::1]


def reference_forward(obs: np.ndarray, row: np.ndarray, layout: NetworkLayout) -> tuple[float, float]:
    """Plain numpy: tanh hidden layer masked by the switches, heading = atan2(o1, o0) in [0, 2pi), sigmoid speed."""
    p = layout.unpack(row)
    z = np.tanh(p["w_in"] @ obs[: layout.n_in] + p["b_hidden"]) * (p["switches"] >= 0.5)
    o = p["w_out"] @ z + p["b_out"]
    return float(np.mod(np.arctan2(o[1], o[0]), 2 * np.pi)), float(1.0 / (1.0 + np.exp(-o[2])))


def _angle_gap(a: float, b: float) -> float:
    d = abs(a - b) % (2 * math.pi)
    return min(d, 2 * math.pi - d)


def _random_row(rng, layout):
    row = init_population(rng, layout, 1)[0]
    row[layout.b_hidden] = rng.normal(size=layout.hidden)  # non-zero biases exercise every term
    row[layout.b_out] = rng.normal(size=3)
    return row


@pytest.mark.parametrize("n_in,hidden", [(1, 1), (9, 20), (4, 7), (13, 3)])
def test_policy_matches_numpy_reference(n_in, hidden):
    rng = np.random.default_rng(n_in * 100 + hidden)
    layout = NetworkLayout(n_in, hidden)
    out = np.zeros(2)
    for _ in range(50):
        row = _random_row(rng, layout)
        obs = rng.normal(size=n_in) * 2.0
        spann_policy(obs, row, out)
        heading, speed = reference_forward(obs, row, layout)
        assert _angle_gap(out[0], heading) < 1e-12
        assert abs(out[1] - speed) < 1e-12
        assert 0.0 <= out[0] < 2 * math.pi
        assert 0.0 <= out[1] <= 1.0


def test_switched_off_unit_has_no_effect():
    rng = np.random.default_rng(1)
    layout = NetworkLayout(5, 6)
    row = _random_row(rng, layout)
    row[layout.switches] = 1.0
    row[layout.switches.start + 2] = 0.0
    obs = rng.normal(size=5)
    a, b = np.zeros(2), np.zeros(2)
    spann_policy(obs, row, a)
    w = row.copy()
    w_in = layout.unpack(w)["w_in"]
    w_in[2, :] += 10.0  # a view into w
    w[layout.w_out.start + 2] += 5.0
    spann_policy(obs, w, b)
    assert np.array_equal(a, b)
    w[layout.switches.start + 2] = 1.0
    spann_policy(obs, w, b)
    assert not np.array_equal(a, b)


def test_all_units_off_leaves_output_biases():
    layout = NetworkLayout(3, 4)
    row = _random_row(np.random.default_rng(2), layout)
    row[layout.switches] = 0.0
    row[layout.b_out] = [0.0, 2.0, 0.0]
    out = np.zeros(2)
    spann_policy(np.ones(3), row, out)
    assert out[0] == pytest.approx(math.pi / 2, abs=1e-15)
    assert out[1] == 0.5


def test_heading_never_reaches_two_pi():
    layout = NetworkLayout(1, 1)
    row = np.zeros(layout.size)
    row[:2] = [1, 1]
    row[layout.b_out] = [1.0, -1e-300, 0.0]  # atan2 of a tiny negative y: -tiny + 2pi rounds to 2pi
    out = np.zeros(2)
    spann_policy(np.zeros(1), row, out)
    assert 0.0 <= out[0] < 2 * math.pi


def test_policy_is_a_first_class_function_of_the_contract_type():
    @njit(types.void(PolicyFn, _vec, _vec, _vec))
    def call(policy, obs, params, out):
        policy(obs, params, out)

    layout = NetworkLayout(4, 5)
    row = _random_row(np.random.default_rng(3), layout)
    obs = np.arange(4.0)
    a, b = np.zeros(2), np.zeros(2)
    call(spann_policy, obs, row, a)
    spann_policy(obs, row, b)
    assert np.array_equal(a, b)


def test_policy_batch_agrees_with_single_calls():
    rng = np.random.default_rng(4)
    layout = NetworkLayout(3, 5)
    pop = init_population(rng, layout, 4)
    obs = rng.normal(size=(6, 3))
    out = np.zeros((4, 6, 2))
    policy_batch(obs, pop, out)
    single = np.zeros(2)
    for p in range(4):
        for m in range(6):
            spann_policy(obs[m], pop[p], single)
            assert np.array_equal(out[p, m], single)


def test_layout_slices_tile_the_row():
    layout = NetworkLayout(9, 20)
    parts = [layout.w_in, layout.b_hidden, layout.w_out, layout.b_out, layout.switches]
    assert parts[0].start == 2
    for a, b in zip(parts, parts[1:]):
        assert a.stop == b.start
    assert layout.crossover_rate == parts[-1].stop
    assert layout.mutation_rate == layout.size - 1
    assert layout.size == 2 + 9 * 20 + 20 + 3 * 20 + 3 + 20 + 2
    g = layout.genome()
    assert sorted(np.concatenate([g.real, g.switches, [g.crossover, g.mutation]])) == list(range(2, layout.size))


def test_init_population():
    layout = NetworkLayout(9, 20)
    pop = init_population(np.random.default_rng(5), layout, 200)
    assert pop.shape == (200, layout.size) and pop.dtype == np.float64
    assert np.all(pop[:, 0] == 9) and np.all(pop[:, 1] == 20)
    assert np.all(pop[:, layout.b_hidden] == 0) and np.all(pop[:, layout.b_out] == 0)
    w = pop[:, layout.w_in].ravel()
    assert abs(w.mean()) < 0.02 and abs(w.std() - 1.0) < 0.02  # N(0, 1)
    assert set(np.unique(pop[:, layout.switches])) == {0.0, 1.0}
    rates = pop[:, [layout.crossover_rate, layout.mutation_rate]]
    assert rates.min() >= 0 and rates.max() < 1 and 0.4 < rates.mean() < 0.6
    hidden = active_hidden(pop, layout)
    assert hidden.dtype == np.int64 and 0 <= hidden.min() and hidden.max() <= 20 and 8 < hidden.mean() < 12
    again = init_population(np.random.default_rng(5), layout, 200)
    assert np.array_equal(pop, again)
    uniform = init_population(np.random.default_rng(5), layout, 50, weight_init="uniform", switch_init="all_on")
    assert np.abs(uniform[:, layout.w_in]).max() <= 1 and np.all(uniform[:, layout.switches] == 1)
    with pytest.raises(ValueError):
        init_population(np.random.default_rng(5), layout, 5, weight_init="xavier")


def test_genome_gates_match_what_the_policy_reads():
    """Genes gated by an off switch change nothing the policy computes; `expressed` zeroes exactly those."""
    from curricdsl.learn.operators import expressed, genotype_distance

    rng = np.random.default_rng(6)
    layout = NetworkLayout(4, 5)
    g = layout.genome()
    for _ in range(20):
        row = _random_row(rng, layout)
        other = row.copy()
        gated_off = (g.gates >= 0) & (row[np.maximum(g.gates, 0)] < 0.5)
        other[g.real[gated_off]] += rng.normal(size=gated_off.sum()) * 100
        assert np.array_equal(expressed(row, g), expressed(other, g))
        assert genotype_distance(row[None], other[None], g)[0, 0] == 0.0
        obs, a, b = rng.normal(size=4), np.zeros(2), np.zeros(2)
        spann_policy(obs, row, a)
        spann_policy(obs, other, b)
        assert np.array_equal(a, b)
        live = g.real[~gated_off]
        other[live[rng.integers(len(live))]] += 1.0
        assert genotype_distance(row[None], other[None], g)[0, 0] == pytest.approx(1.0, abs=1e-12)
    bounded = layout.genome(weight_limit=3.0)
    assert np.all(bounded.lower == -3.0) and np.all(bounded.upper == 3.0) and bounded.bounded


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_in=st.integers(1, 6), hidden=st.integers(1, 6),
       changes=st.integers(1, 12))
def test_policy_key_names_what_the_policy_reads(seed, n_in, hidden, changes):
    """A change on a switched-off unit's genes or the rates keeps the key and every action, bit for bit; a
    change on a gene the policy reads changes the key (the Memo would otherwise reuse a wrong fitness)."""
    rng = np.random.default_rng(seed)
    layout = NetworkLayout(n_in, hidden)
    row = _random_row(rng, layout)
    row[layout.switches] = rng.random(hidden)
    off = np.flatnonzero(row[layout.switches] < 0.5)
    unread = [layout.crossover_rate, layout.mutation_rate]
    for h in off:
        unread += [layout.w_in.start + h * n_in + j for j in range(n_in)]
        unread += [layout.b_hidden.start + h] + [layout.w_out.start + k * hidden + h for k in range(3)]
        unread += [layout.switches.start + h]  # any other value below 0.5 leaves the unit off
    twin = row.copy()
    for g in rng.choice(unread, size=min(changes, len(unread)), replace=False):
        twin[g] = rng.uniform(0.0, 0.49) if layout.switches.start <= g < layout.switches.stop else rng.normal()
    assert policy_key(twin, layout) == policy_key(row, layout)
    a, b = np.zeros(2), np.zeros(2)
    for obs in rng.normal(size=(5, n_in)) * 3.0:
        spann_policy(obs, row, a)
        spann_policy(obs, twin, b)
        assert np.array_equal(a, b)
    read = [g for g in range(layout.size) if g not in set(unread)]
    g = int(rng.choice(read))
    other = row.copy()
    other[g] = other[g] + 1.0 if not (layout.switches.start <= g < layout.switches.stop) else 1.0 - other[g]
    assert policy_key(other, layout) != policy_key(row, layout)
