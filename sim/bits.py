"""A row of the sheep step as a bit mask: bit j of an int64 for sheep j, while the flock fits in one word.

Walking the set bits of a mask (lowest first, by counting trailing zeros) visits the sheep a row selects in
index order, as a loop over every sheep with a test would, without the test, whose outcome, with a few sheep
taken in a row of twenty, is one the branch predictor cannot learn (the walk measured 1.07-1.08x faster on
the driving rows).
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

# Sheep per mask: an int64's bits. A wider flock takes the loops over every sheep instead.
MASK_BITS = 64


@intrinsic
def trailing_zeros(typingctx, x):
    """The index of the lowest set bit of the int64 x (x must not be 0: the result is then undefined)."""
    if x != types.int64:
        return None

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        cttz = builder.module.declare_intrinsic("llvm.cttz", [i64], ir.FunctionType(i64, [i64, ir.IntType(1)]))
        # the flag says 0 is never passed: one tzcnt instruction, no test for zero
        return builder.call(cttz, [args[0], ir.Constant(ir.IntType(1), 1)])

    return types.int64(types.int64), codegen
