"""The hidden units' tanh (curricdsl.learn.tanh) is libm's, bit for bit, and the policy's two paths agree."""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from curricdsl.learn.network import NetworkLayout, heading_from_xy, init_population, sigmoid, spann_policy
from curricdsl.learn.tanh import libm_agrees, tanh_block, tanh_lanes
from sim.kernel_types import ACTION_SIZE

LIBM = libm_agrees()
needs_glibc = pytest.mark.skipif(not LIBM, reason="this machine's libm tanh is not glibc's FMA variant")


@njit(cache=True)
def _one_by_one(x, out):
    for i in range(x.size):
        out[i] = tanh_lanes(x[i])


@njit(cache=True)
def _libm(x, out):
    for i in range(x.size):
        out[i] = math.tanh(x[i])


def _edges() -> np.ndarray:
    """Inputs around every boundary of glibc's branches, both signs, and the special values."""
    out = []
    for v in (2.0 ** -55, 0.125, 0.1732867951399863, 0.25, 0.5, 0.5198603854199589, 1.0, 10.0, 19.4, 22.0):
        out += list(v * (1.0 + np.arange(-300, 301) * 2.0 ** -52))
    out = np.array(out)
    return np.concatenate([out, -out, [0.0, -0.0, np.inf, -np.inf, 5e-324, -5e-324, 1e-310, 1e300, -1e300]])


def _bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.int64)


@needs_glibc
def test_tanh_is_libms_bit_for_bit():
    rng = np.random.default_rng(7)
    x = np.concatenate([_edges(), rng.standard_normal(200_000) * 3, rng.uniform(-30, 30, 200_000),
                        np.sign(rng.uniform(-1, 1, 100_000)) * 10.0 ** rng.uniform(-20, 1.6, 100_000)])
    want, lanes = np.empty_like(x), x.copy()
    _libm(x, want)
    tanh_block(lanes, 0, x.size)
    assert np.array_equal(_bits(lanes), _bits(want))


def test_lanes_and_one_at_a_time_agree():
    # the vectorised loop and a scalar call are the same operations: the same bits on any machine
    rng = np.random.default_rng(8)
    x = np.concatenate([_edges(), rng.standard_normal(50_000) * 4, [np.nan, -np.nan]])
    one, lanes = np.empty_like(x), x.copy()
    _one_by_one(x, one)
    tanh_block(lanes, 0, x.size)
    assert np.array_equal(_bits(one[:-2]), _bits(lanes[:-2]))
    assert np.isnan(lanes[-2:]).all() and np.isnan(one[-2:]).all()


def test_tanh_is_within_two_ulps_of_the_true_value():
    # an independent check, whatever the libm: the exact tanh at 50 digits, and glibc's bound for its tanh
    getcontext().prec = 50
    rng = np.random.default_rng(9)
    x = np.concatenate([rng.standard_normal(300) * 3, [1e-12, 0.3, 0.7, 1.2, 5.0, 21.9, 23.0]])
    got = x.copy()
    tanh_block(got, 0, x.size)
    for v, g in zip(x, got):
        e2x = (Decimal(float(v)) * 2).exp()
        exact = float((e2x - 1) / (e2x + 1))
        assert abs(g - exact) <= 2 * math.ulp(exact), (v, g, exact)


@settings(max_examples=80, deadline=None)
@given(n_in=st.integers(1, 12), hidden=st.integers(1, 80), seed=st.integers(0, 2**31), nan_switch=st.booleans())
def test_the_policys_lanes_are_its_scalar_path(n_in, hidden, seed, nan_switch):
    # with room past the action the units' tanh run in lanes, without it one by one: the same action, bit for
    # bit; more units than the rollout's scratch holds take the scalar path there too
    rng = np.random.default_rng(seed)
    layout = NetworkLayout(n_in, hidden)
    row = init_population(rng, layout, 1)[0]
    row[layout.b_hidden] = rng.normal(size=hidden) * 3
    if nan_switch:
        row[layout.switches.start + int(rng.integers(hidden))] = np.nan  # on, as the Memo reads it
    for _ in range(5):
        obs = rng.normal(size=n_in + 1) * 3
        obs[n_in] = 0.0
        small, large = np.zeros(2), np.full(ACTION_SIZE, np.nan)
        spann_policy(obs, row, small)
        spann_policy(obs, row, large)
        assert np.array_equal(_bits(small), _bits(large[:2]))


@needs_glibc
def test_the_policy_is_the_libm_policy():
    # the policy as it was before its tanh ran in lanes: math.tanh unit by unit
    @njit
    def libm_policy(obs, params, out):
        n_in, hidden = int(params[0]), int(params[1])
        b_hidden = 2 + hidden * n_in
        w_out = b_hidden + hidden
        b_out = w_out + 3 * hidden
        rho = b_out + 3
        ox, oy, os_ = params[b_out], params[b_out + 1], params[b_out + 2]
        for h in range(hidden):
            if params[rho + h] < 0.5:
                continue
            a = params[b_hidden + h]
            for j in range(n_in):
                a += params[2 + h * n_in + j] * obs[j]
            z = math.tanh(a)
            ox += params[w_out + h] * z
            oy += params[w_out + hidden + h] * z
            os_ += params[w_out + 2 * hidden + h] * z
        out[0], out[1], out[2] = ox, oy, os_

    rng = np.random.default_rng(10)
    layout = NetworkLayout(9, 20)
    pop = init_population(rng, layout, 40)
    pop[:, layout.b_hidden] = rng.normal(size=(40, 20))
    for row in pop:
        obs = rng.normal(size=10) * 2
        obs[9] = 0.0
        raw, action = np.zeros(3), np.zeros(ACTION_SIZE)
        libm_policy(obs, row, raw)
        spann_policy(obs, row, action)
        # the same outputs make the same heading and speed (spann_policy's own arithmetic after the sums)
        assert action[0] == heading_from_xy(raw[0], raw[1]) and action[1] == sigmoid(raw[2])
