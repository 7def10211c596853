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


# A compare of several lanes made into mask bits at once: one vector compare and one movmsk, where a loop
# building the mask shifts a bit out of every lane and ORs the lanes together at its end (1.04x on the driving
# row's rollout, measured on a Zen 3).
CHUNK = 4


@intrinsic
def chunk_below(typingctx, row, start, bound):
    """The mask of row[start + b] < bound, bit b for b < CHUNK, of a contiguous 1-d float64 row holding CHUNK
    values from start on (not checked: the caller's row is whole chunks)."""
    if not (isinstance(row, types.Array) and row.dtype == types.float64 and row.ndim == 1 and row.layout == "C"
            and isinstance(start, types.Integer) and bound == types.float64):
        return None

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        index = context.cast(builder, args[1], signature.args[1], types.intp)
        vector = ir.VectorType(ir.DoubleType(), CHUNK)
        values = builder.load(builder.bitcast(builder.gep(ary.data, [index]), vector.as_pointer()), align=8)
        splat = ir.Constant(vector, ir.Undefined)
        for lane in range(CHUNK):
            splat = builder.insert_element(splat, args[2], ir.Constant(ir.IntType(32), lane))
        below = builder.fcmp_ordered("<", values, splat)
        return builder.zext(builder.bitcast(below, ir.IntType(CHUNK)), ir.IntType(64))

    return types.int64(row, start, types.float64), codegen
