"""Every built-in's kernel helper (curricdsl.compiler.emit.HELPERS, compiled by numba) gives the same bits as its
reference implementation (curricdsl.prelude) at the edges of the float range: signed zeros, subnormals,
1e-300, 1e200, 1e308, infinities and nan; and the conventions the docs promise hold there (hypot-based
lengths that do not overflow, bearing in [0, 2 pi) and 0 for equal points)."""

from __future__ import annotations

import itertools
import math
import struct

import pytest
from numba import njit

from curricdsl import prelude
from curricdsl.compiler import emit

EDGES = [0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e-160, 1.0, -1.0, 2.5, math.pi, 2 * math.pi, 7.0,
         1e154, 1e200, -1e200, 1e308, -1e308, math.inf, -math.inf, math.nan]
POINTS = [(x, y) for x, y in itertools.product(EDGES, repeat=2)]


@pytest.fixture(scope="module")
def helpers():
    """The helpers' source, compiled as the generated modules compile it."""
    space = {"math": math, "njit": njit, "TWO_PI": 2.0 * math.pi}
    for name, (_, source) in emit.HELPERS.items():
        exec(f"@njit({emit.HELPER_OPTIONS})\n" + source, space)  # noqa: S102 (our own fixed source)
    return space


def kernel(helpers, name: str):
    """What a kernel calls for the built-in `name`: a helper, or a math function wrapped in njit."""
    call = prelude.FUNCTIONS[name].kernel
    if call.startswith("_"):
        return helpers[call]
    fn = eval(call, {"math": math, "abs": abs})  # noqa: S307 (a name from our own table)
    return njit(error_model="numpy")(lambda *args: fn(*args))


def bits(value) -> tuple:
    values = value if isinstance(value, tuple) else (value,)
    return tuple("nan" if v != v else struct.pack("<d", v) for v in values)


@pytest.mark.parametrize("name", ["dist", "norm", "unit", "angle", "bearing", "clip", "sqrt", "exp", "log",
                                  "cos", "sin", "atan2", "min", "max", "abs"])
def test_kernel_helpers_give_the_reference_bits(helpers, name):
    fn = prelude.FUNCTIONS[name]
    compiled = kernel(helpers, name)
    params = (prelude.SCALAR, prelude.SCALAR) if fn.variadic else fn.params
    pools = [POINTS if p == prelude.VECTOR else EDGES for p in params]
    if len(pools) == 3:  # clip: every value against a few bounds
        pools = [EDGES, [-1.0, 0.0, -0.0, math.nan], [1.0, 0.0, 1e308, math.nan]]
    elif params == (prelude.VECTOR, prelude.VECTOR):  # dist, bearing: every point against a few
        pools = [POINTS[::7], POINTS]
    mismatches = [(args, fn.reference(*args), compiled(*args)) for args in itertools.product(*pools)
                  if bits(fn.reference(*args)) != bits(compiled(*args))]
    assert mismatches == [], mismatches[:5]


def test_lengths_do_not_overflow_or_vanish():
    assert prelude.dist((0.0, 0.0), (1e200, 1e200)) == pytest.approx(math.sqrt(2) * 1e200, rel=1e-15)
    assert prelude.norm((3e-300, 4e-300)) == pytest.approx(5e-300, rel=1e-15)
    assert prelude.norm((1e308, 1e308)) == pytest.approx(math.sqrt(2) * 1e308, rel=1e-15)  # finite, just
    assert prelude.norm((1.5e308, 1.5e308)) == math.inf  # the true length is beyond the float range
    assert prelude.norm((5e-324, 0.0)) == 5e-324
    assert prelude.unit((1e200, 1e200)) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)), rel=1e-15)
    assert prelude.unit((1e-300, 0.0)) == (1.0, 0.0)
    assert prelude.unit((0.0, -0.0)) == (0.0, 0.0)
    assert math.isnan(prelude.norm((math.nan, 1.0))) and prelude.norm((math.inf, math.nan)) == math.inf
    for x, y in POINTS:  # exact against the true length, to an ulp or so, wherever it is finite
        true = math.hypot(x, y)
        if math.isfinite(true) and true > 0:
            assert abs(prelude.norm((x, y)) - true) <= 2 * math.ulp(true), (x, y)


def test_bearing_is_in_zero_to_two_pi_and_zero_for_equal_points():
    for a, b in itertools.product(POINTS[::5], POINTS[::3]):
        value = prelude.bearing(a, b)
        if not math.isnan(value):
            assert 0.0 <= value < 2 * math.pi and math.copysign(1.0, value) == 1.0, (a, b, value)
    for a in POINTS:  # a point and itself, and zeros of either sign
        if all(math.isfinite(c) for c in a):
            assert bits(prelude.bearing(a, a)) == bits(0.0)
    assert bits(prelude.bearing((0.0, 0.0), (-0.0, -0.0))) == bits(0.0)
    assert bits(prelude.bearing((0.0, 0.0), (1.0, -0.0))) == bits(0.0)  # atan2 gives -0.0 here
    assert prelude.bearing((0.0, 0.0), (1.0, -1e-300)) == 0.0  # 2 pi - 1e-300 rounds to 2 pi: wrapped to 0
    assert prelude.bearing((0.0, 0.0), (-1.0, -0.0)) == math.pi  # pointing left is pi, from either zero
    assert prelude.bearing((0.0, 0.0), (0.0, -1.0)) == pytest.approx(1.5 * math.pi)


def test_the_table_is_the_one_source():
    """Every built-in has its row; the checker, the IR and the emitter read it."""
    from curricdsl.check import scope
    from curricdsl.compiler import ir

    assert scope.FUNCTIONS is prelude.FUNCTIONS
    assert set(ir.SIGNATURES) == {n for n, f in prelude.FUNCTIONS.items() if f.reference is not None}
    for f in prelude.FUNCTIONS.values():
        assert (f.reference is None) == (f.kernel is None) == (f.name in ("heading", "prev", "change", "potential"))
        if f.kernel and f.kernel.startswith("_"):
            assert f.kernel in emit.HELPERS
