"""The hidden units' tanh: glibc's, bit for bit, written so that a loop over several units vectorises.

The networks were trained with libm's tanh, which on this project's machines is glibc's: tanh(x) from
t = expm1(2|x|) or expm1(-2|x|) (sysdeps/ieee754/dbl-64/s_tanh.c), and expm1 in the variant glibc picks on a
CPU with FMA (s_expm1.c compiled with -mfma: its fused multiply-adds are where GCC contracted them). A libm
call a unit is a call the compiler cannot vectorise, and it was the largest part of a network's step. Here
every branch of both functions is computed and the right one selected, each with the same operations in the
same order (fma where glibc's compiled code fuses), so a loop of tanh_lanes over the active units runs in
SIMD lanes and gives the same bits as libm. tests/test_tanh.py holds it to math.tanh.

The algorithm (argument reduction by k ln 2, the rational approximation of expm1 on [-ln2/2, ln2/2] with the
coefficients Q1..Q5, the reconstruction for each k) is Sun's fdlibm, as glibc carries it.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit
from numba.core import types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c rounded once (LLVM's llvm.fma: the FMA instruction, or an exact library call without one)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


LN2_HI = 6.93147180369123816490e-01  # 0x3fe62e42 fee00000: k * LN2_HI is exact for the k here
LN2_LO = 1.90821492927058770002e-10
INVLN2 = 1.44269504088896338700e+00
Q1 = -3.33333333333331316428e-02
Q2 = 1.58730158725481460165e-03
Q3 = -7.93650757867487942473e-05
Q4 = 4.00821782732936239552e-06
Q5 = -2.01099218183624371326e-07
# glibc compares the high word of |u|: hx > 0x3fd62e42 (|u| > ln2 / 2) and hx < 0x3ff0a2b2 (|u| < 1.5 ln2),
# which are these comparisons of values (a double with the high word h and a zero low word)
HALF_LN2_ABOVE = float(np.array([0x3FD62E43 << 32], dtype=np.int64).view(np.float64)[0])
THREE_HALVES_LN2 = float(np.array([0x3FF0A2B2 << 32], dtype=np.int64).view(np.float64)[0])
TINY = 2.0 ** -55  # below it tanh(x) = x (1 + x)
SATURATED = 22.0  # from it on tanh(x) = +-1


@njit(cache=True, inline="always")
def _pow2(k):
    """2^k, exactly, for |k| < 128: a product of the powers 2^(2^b) of k's bits, with no table, whose loads
    would keep the loop from vectorising (glibc adds k to the exponent's bits instead)."""
    a = abs(k)
    p = 2.0 if a & 1 else 1.0
    p *= 4.0 if a & 2 else 1.0
    p *= 16.0 if a & 4 else 1.0
    p *= 256.0 if a & 8 else 1.0
    p *= 65536.0 if a & 16 else 1.0
    p *= 4294967296.0 if a & 32 else 1.0
    p *= 18446744073709551616.0 if a & 64 else 1.0
    return p if k >= 0 else 1.0 / p


@njit(cache=True, inline="always")
def _expm1_lanes(u):
    """glibc's expm1(u) for 2^-54 <= |u| < 44 (all tanh asks), every branch computed, the right one kept."""
    reduce = abs(u) >= HALF_LN2_ABOVE
    near = abs(u) < THREE_HALVES_LN2
    positive = u > 0.0
    k_near = 1 if positive else -1
    # the lanes whose result is not kept still convert: keep their k in range (|u| < 44 is left as it is)
    k_far = int(INVLN2 * (u if abs(u) < 64.0 else 0.0) + (0.5 if positive else -0.5))
    k = (k_near if near else k_far) if reduce else 0
    t = float(k)
    hi = (u - LN2_HI if positive else u + LN2_HI) if near else fma(-t, LN2_HI, u)
    lo = (LN2_LO if positive else -LN2_LO) if near else t * LN2_LO
    r = hi - lo
    c = (hi - r) - lo
    x = r if reduce else u
    c = c if reduce else 0.0
    hfx = 0.5 * x
    hxs = x * hfx
    h2 = hxs * hxs
    r1 = fma(h2 * h2, fma(hxs, Q5, Q4), fma(h2, fma(hxs, Q3, Q2), fma(hxs, Q1, 1.0)))
    tt = fma(-r1, hfx, 3.0)
    e = ((r1 - tt) / fma(-x, tt, 6.0)) * hxs
    if_k0 = x - fma(x, e, -hxs)
    e = fma(x, e - c, -c) - hxs
    if_k_minus1 = fma(0.5, x - e, -0.5)
    if_k1 = (e - (x + 0.5)) * -2.0 if x < -0.25 else fma(x - e, 2.0, 1.0)
    two_k = _pow2(k)
    two_minus_k = 1.0 / two_k
    if_far = (1.0 - (e - x)) * two_k - 1.0  # k <= -2 or k > 56
    if_small_k = ((1.0 - two_minus_k) - (e - x)) * two_k  # 2 <= k < 20
    if_large_k = ((x - (e + two_minus_k)) + 1.0) * two_k  # 20 <= k <= 56
    y = if_large_k
    y = if_small_k if k < 20 else y
    y = if_far if (k <= -2 or k > 56) else y
    y = if_k1 if k == 1 else y
    y = if_k_minus1 if k == -1 else y
    return if_k0 if k == 0 else y


@njit(cache=True, inline="always")
def tanh_lanes(x):
    """tanh(x), as glibc computes it, without a branch (see the module docstring)."""
    ax = abs(x)
    big = ax >= 1.0
    t = _expm1_lanes(2.0 * ax if big else -2.0 * ax)
    q = (2.0 if big else -t) / (t + 2.0)
    z = 1.0 - q if big else q
    z = z if ax < SATURATED else 1.0
    z = z if x >= 0.0 else -z
    z = x * (1.0 + x) if ax < TINY else z
    z = x if ax == 0.0 else z
    return (x + x) if ax != ax else z  # NaN


# error_model="numpy": a division by zero in a lane that is not kept gives inf or nan instead of raising, so no
# test guards each division and the loop vectorises
@njit(cache=True, error_model="numpy")
def tanh_block(buf, lo, hi):
    """buf[lo:hi] = tanh(buf[lo:hi]) in place (0 <= lo <= hi <= buf.size)."""
    # unsigned indices: no wrap-around test of a negative index, which keeps the loop from vectorising
    for i in range(np.uint64(lo), np.uint64(hi)):
        buf[i] = tanh_lanes(buf[i])


def libm_agrees(samples: int = 20_000, seed: int = 0) -> bool:
    """Whether this machine's math.tanh (libm) is the one ported here, on a spread of inputs."""
    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.standard_normal(samples) * 3, rng.uniform(-25, 25, samples)])
    ours = x.copy()
    tanh_block(ours, 0, ours.size)
    return all(math.tanh(v) == w for v, w in zip(x.tolist(), ours.tolist()))
