"""Random well-typed expressions give the same value compiled (numba) and interpreted (the reference semantics).

Each hypothesis example is a curriculum with a random pass criterion and one instruction of random rules (scalars as amounts, booleans as
conditions, vectors through norm and bearing), lets used under prev and bound again, and defs inlined; its per-rule kernel is
compared with curricdsl.compiler.interpret.rule_values on frames that include zeros, coinciding points,
negative and huge values, so division by zero, sqrt/log of negatives and overflow are all exercised.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from curricdsl.compiler import api, emit, interpret, ir
from curricdsl.compiler.build import load, module_name, write
from sim.vocabulary import BY_NAME, FRAME_SIZE, S_MEMORY, S_T

pytestmark = pytest.mark.slow  # the longest property test: started first (conftest)

TEMPLATE = """curriculum prop "random rules"

goal:
    world strombom(N = 10, n = 5)

analysis:
    skill s measure furthest_dist

entry:
    sense shepherd - gcm, bias
    act heading in [0, 2 * pi], speed in [0, 1]

assessment a:
    start sheep scattered in box(75, 75, 150, 150); shepherd at (0, 0)
    steps 100
    pass when {p}

strategy:
    learner spann_r

const k1 = 2.5
const k2 = -0.75 * k1
def sq(x) = x * x
def lerp(a, b, s) = a + (b - a) * s
def moved(x) = x - prev(x)

instruction e teaches s:
    let u = {u}
    let w = {w}
{rules}
    let u = u * 2 + t
    award u + sq(u) + prev(u)
    let w = (u, norm(w))
    award norm(w) + norm(prev(w))

formative:
    train s with e on a
"""

SCALARS = ["furthest_dist", "f_N", "spread", "t", "T", "r_a", "shepherd_speed", "nearest_sheep_dist", "L", "k1",
           "k2", "pi", "heading(shepherd)"]
VECTORS = ["shepherd", "gcm", "furthest", "collect_point", "drive_point", "goal"]
numbers = st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.0, 1e-3, 1e5, 1e300, 7.25])


@functools.lru_cache(maxsize=None)
def scalar(depth: int, in_prev: bool, lets: bool):
    names = SCALARS + (["u"] if lets else []) + ([] if in_prev else ["heading(prev(shepherd))"])
    leaves = st.one_of(st.sampled_from(names), numbers.map(repr))
    if depth == 0:
        return leaves
    s = lambda: scalar(depth - 1, in_prev, lets)  # noqa: E731
    v = lambda: vector(depth - 1, in_prev, lets)  # noqa: E731
    b = lambda: boolean(depth - 1, in_prev, lets)  # noqa: E731
    options = [
        leaves,
        st.tuples(s(), st.sampled_from(["+", "-", "*", "/", "**"]), s()).map(lambda x: f"({x[0]} {x[1]} {x[2]})"),
        s().map(lambda a: f"(-{a})"),
        st.tuples(st.sampled_from(["abs", "sqrt", "exp", "log", "cos", "sin", "sq"]), s()).map(
            lambda x: f"{x[0]}({x[1]})"),
        st.tuples(st.sampled_from(["atan2", "angle", "min", "max"]), s(), s()).map(
            lambda x: f"{x[0]}({x[1]}, {x[2]})"),
        st.tuples(s(), s(), s()).map(lambda x: f"clip({x[0]}, {x[1]}, {x[2]})"),
        st.tuples(s(), s(), s()).map(lambda x: f"min({x[0]}, {x[1]}, {x[2]})"),
        st.tuples(s(), s(), s()).map(lambda x: f"lerp({x[0]}, {x[1]}, {x[2]})"),
        st.tuples(st.sampled_from(["dist", "bearing"]), v(), v()).map(lambda x: f"{x[0]}({x[1]}, {x[2]})"),
        v().map(lambda a: f"norm({a})"),
    ]
    if not in_prev:
        options += [scalar(depth - 1, True, lets).map(lambda a: f"prev({a})"),
                    scalar(depth - 1, True, lets).map(lambda a: f"change({a})"),
                    scalar(depth - 1, True, lets).map(lambda a: f"moved({a})")]
    _ = b
    return st.one_of(options)


@functools.lru_cache(maxsize=None)
def vector(depth: int, in_prev: bool, lets: bool):
    leaves = st.sampled_from(VECTORS + (["w"] if lets else []))
    if depth == 0:
        return leaves
    s = lambda: scalar(depth - 1, in_prev, lets)  # noqa: E731
    v = lambda: vector(depth - 1, in_prev, lets)  # noqa: E731
    options = [
        leaves,
        st.tuples(s(), s()).map(lambda x: f"({x[0]}, {x[1]})"),
        st.tuples(v(), st.sampled_from(["+", "-"]), v()).map(lambda x: f"({x[0]} {x[1]} {x[2]})"),
        st.tuples(s(), v()).map(lambda x: f"({x[0]} * {x[1]})"),
        st.tuples(v(), s()).map(lambda x: f"({x[0]} * {x[1]})"),
        st.tuples(v(), s()).map(lambda x: f"({x[0]} / {x[1]})"),
        v().map(lambda a: f"(-{a})"),
        v().map(lambda a: f"unit({a})"),
    ]
    if not in_prev:
        options += [vector(depth - 1, True, lets).map(lambda a: f"prev({a})"),
                    vector(depth - 1, True, lets).map(lambda a: f"change({a})")]
    return st.one_of(options)


@functools.lru_cache(maxsize=None)
def boolean(depth: int, in_prev: bool, lets: bool):
    leaves = st.sampled_from(["force"] + ([] if in_prev else ["prev(force)"]))
    s = lambda: scalar(max(depth - 1, 0), in_prev, lets)  # noqa: E731
    compare = st.tuples(s(), st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), s()).map(
        lambda x: f"({x[0]} {x[1]} {x[2]})")
    if depth == 0:
        return st.one_of(leaves, compare)
    b = lambda: boolean(depth - 1, in_prev, lets)  # noqa: E731
    return st.one_of(leaves, compare,
                     st.tuples(b(), st.sampled_from(["and", "or", "==", "!="]), b()).map(
                         lambda x: f"({x[0]} {x[1]} {x[2]})"),
                     b().map(lambda a: f"(not {a})"))


@functools.lru_cache(maxsize=None)
def rule(depth: int):
    s, v, b = scalar(depth, False, True), vector(depth, False, True), boolean(depth, False, True)
    shaped = scalar(depth, True, True)  # potential reads it on the frame before: no prev inside
    return st.one_of(
        s.map(lambda a: f"award {a}"),
        st.tuples(s, b).map(lambda x: f"award once {x[0]} when {x[1]}"),
        s.map(lambda a: f"punish once {a}"),
        st.tuples(s, b, s).map(lambda x: f"award {x[0]} when {x[1]} else punish once {x[2]}"),
        shaped.map(lambda a: f"award potential({a})"),
        st.tuples(shaped, st.sampled_from(["0.5", "1", "0.9"])).map(lambda x: f"punish potential({x[0]}, {x[1]})"),
        st.tuples(s, b, s).map(lambda x: f"award {x[0]} when {x[1]} else punish {x[2]}"),
        st.tuples(b, s).map(lambda x: f"punish {x[1]} when {x[0]}"),
        v.map(lambda a: f"award norm({a})"),
        v.map(lambda a: f"award bearing((1, 2), {a})"),
        st.tuples(s, b, b, s).map(lambda x: f"award {x[0]} when {x[1]} else award 1 when {x[2]} else punish {x[3]}"),
    )


def frames(count: int = 48, seed: int = 11):
    """(prev, cur) pairs: ordinary values, then zeros, coinciding points, negatives and huge values."""
    rng = np.random.default_rng(seed)
    prevs = rng.uniform(-50, 200, (count, FRAME_SIZE))
    curs = prevs + rng.normal(0, 2, (count, FRAME_SIZE))
    for f in (prevs, curs):
        f[:, BY_NAME["force"].slots[0]] = rng.integers(0, 2, count)
        f[:, BY_NAME["shepherd_heading"].slots[0]] = rng.uniform(0, 2 * math.pi, count)
    curs[:, S_T] = rng.integers(0, 5, count)
    prevs[:, S_T] = np.maximum(curs[:, S_T] - 1, 0)
    prevs[:, S_MEMORY:] = rng.integers(0, 2, (count, FRAME_SIZE - S_MEMORY))  # `once` clauses paid or not yet
    curs[:, S_MEMORY:] = prevs[:, S_MEMORY:]  # carried, as the rollout does
    curs[0], prevs[0] = 0.0, 0.0  # everything zero (t = 0 too)
    curs[1] = prevs[1] = 3.0  # all points coincide
    curs[2], prevs[2] = -curs[2], -prevs[2]  # negatives under sqrt, log, **
    curs[3] *= 1e154  # squares overflow
    curs[4, : BY_NAME["furthest_dist"].slots[0]] = curs[4, 0]  # shepherd = gcm = furthest
    return np.ascontiguousarray(prevs), np.ascontiguousarray(curs)


def same(a: float, b: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b or math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)


def compile_rules(text: str, root):
    """The instruction's IR and its compiled per-rule and reward kernels (observe and pass tests left out).
    A drawn rule whose numbers alone fold to inf or nan (`log(0)`, `1e300 * 1e300`) is refused by the checker
    (E062): such a draw is not a test of the kernels."""
    from curricdsl.errors import WorkError

    try:
        g = api.generate(text.encode(), "prop.curric")
    except WorkError as err:
        assume({d.code for d in getattr(err, "diagnostics", ())} != {"E062"})  # skip such a draw
        raise
    plan = g.plan
    reduced = emit.Plan(**{**plan.__dict__, "senses": (), "hierarchy": (), "concurrent": ()})
    code = emit.module(reduced)
    name = module_name("prop", code)
    module = load(name, write(code, name, root))
    return plan.instructions[0], plan.assessments[0][1], module


@settings(max_examples=5, print_blob=False, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                                                 HealthCheck.function_scoped_fixture])
@given(u=scalar(2, True, False), w=vector(2, True, False), p=boolean(2, True, False),  # p: a pass test holds no prev (E083)
       rules=st.lists(rule(3), min_size=10, max_size=14))
def test_compiled_equals_interpreted(tmp_path, u, w, p, rules):
    text = TEMPLATE.format(u=u, w=w, p=p, rules="\n".join("    " + r for r in rules))
    instruction, test, module = compile_rules(text, tmp_path)
    prevs, curs = frames()
    out = np.zeros(len(rules) + 2)
    for prev, cur in zip(prevs, curs):
        mirror = cur.copy()
        module.rules_e(prev, cur, out)
        want = interpret.rule_values(instruction, prev, mirror)
        np.testing.assert_array_equal(cur, mirror)  # the same memory written
        for k, (got, ref) in enumerate(zip(out, want)):
            shown = rules[k] if k < len(rules) else "a rule after a let is bound again"
            assert same(float(got), ref), f"rule {k + 1}: {shown}: compiled {got!r}, interpreted {ref!r}"
        total = interpret.reward(instruction, prev, cur)
        assert same(float(module.reward_e(prev, cur)), total)
        assert bool(module.passes_a(cur)) == interpret.evaluate(test, cur, cur), p  # one frame


def test_interpreter_ieee_rules():
    assert interpret.div(1.0, 0.0) == math.inf and interpret.div(-1.0, 0.0) == -math.inf
    assert math.isnan(interpret.div(0.0, 0.0))
    assert math.isnan(interpret.sqrt(-1.0)) and interpret.log(0.0) == -math.inf and math.isnan(interpret.log(-2.0))
    assert interpret.exp(1e4) == math.inf and math.isnan(interpret.cos(math.inf))
    assert interpret.power(0.0, -1.0) == math.inf and interpret.power(-0.0, -1.0) == -math.inf
    assert math.isnan(interpret.power(-8.0, 1 / 3)) and interpret.power(-10.0, 401.0) == -math.inf
    assert math.isnan(interpret.fmin(math.nan, 1.0)) and math.isnan(interpret.fmin(1.0, math.nan))
    assert interpret.unit((0.0, 0.0)) == (0.0, 0.0)
    assert interpret.angle(0.1, 2 * math.pi - 0.1) == pytest.approx(0.2)
    assert interpret.bearing((0.0, 0.0), (0.0, -1.0)) == pytest.approx(1.5 * math.pi)


def test_folding_uses_the_reference_semantics():
    low = ir.Lowerer({}, {})
    from curricdsl.syntax import ast as A

    one, zero = A.Number(value=1.0), A.Number(value=0.0)
    folded = low.expr(A.Binary(op="/", left=one, right=zero))
    assert folded == ir.Const(math.inf)
    assert emit.number(folded.value) == "math.inf"
    kept = low.expr(A.Binary(op="/", left=one, right=A.Name(id="t")))
    assert isinstance(kept, ir.Arith) and kept.b == ir.Read("t", ir.CUR)
