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
# row's rollout, measured on a Zen 3). Written as vectors also because LLVM runs a loop over a row 8 columns an
# iteration, which leaves a 20-sheep row a scalar tail of 4.
CHUNK = 4


@intrinsic
def distance_chunk(typingctx, out, x, y, start, xi, yi, i, N, bound):
    """CHUNK squared distances from (xi, yi) to the points (x[j], y[j]), j = start ... start + CHUNK - 1, as
    vectors: out[j] = (xi - x[j])^2 + (yi - y[j])^2, or +inf where j >= N or j == i; returns the mask of
    out[j] < bound (bit b for column start + b). out, x, y: contiguous 1-d float64 holding the chunk (not
    checked). The same operations in the same order as the scalar expression (no fused multiply-add), so the
    same bits. A 20-sheep row: 7.4 ns, against 15.6 ns for the loop (its scalar tail of 4 cost as much as the
    16 columns before it: the rows of a random flock timed in a loop, on a Zen 3)."""
    f64 = types.float64
    ok = all(isinstance(a, types.Array) and a.dtype == f64 and a.ndim == 1 and a.layout == "C" for a in (out, x, y))
    if not (ok and all(isinstance(a, types.Integer) for a in (start, i, N)) and xi == f64 and yi == f64
            and bound == f64):
        return None

    def codegen(context, builder, signature, args):
        rows = [context.make_array(signature.args[k])(context, builder, args[k]) for k in range(3)]
        first, index, count = (context.cast(builder, args[k], signature.args[k], types.int64) for k in (3, 6, 7))
        double, i64 = ir.DoubleType(), ir.IntType(64)
        vector, lanes = ir.VectorType(double, CHUNK), ir.VectorType(i64, CHUNK)

        def splat(value, kind):
            out = ir.Constant(kind, ir.Undefined)
            for lane in range(CHUNK):
                out = builder.insert_element(out, value, ir.Constant(ir.IntType(32), lane))
            return out

        def at(ary):
            index_p = context.cast(builder, args[3], signature.args[3], types.intp)
            return builder.bitcast(builder.gep(ary.data, [index_p]), vector.as_pointer())

        dx = builder.fsub(splat(args[4], vector), builder.load(at(rows[1]), align=8))
        dy = builder.fsub(splat(args[5], vector), builder.load(at(rows[2]), align=8))
        q = builder.fadd(builder.fmul(dx, dx), builder.fmul(dy, dy))
        columns = builder.add(splat(first, lanes), ir.Constant(lanes, [ir.Constant(i64, b) for b in range(CHUNK)]))
        valid = builder.and_(builder.icmp_signed("<", columns, splat(count, lanes)),
                             builder.icmp_signed("!=", columns, splat(index, lanes)))
        q = builder.select(valid, q, splat(ir.Constant(double, float("inf")), vector))
        builder.store(q, at(rows[0]), align=8)
        below = builder.fcmp_ordered("<", q, splat(args[8], vector))
        return builder.zext(builder.bitcast(below, ir.IntType(CHUNK)), i64)

    return types.int64(out, x, y, start, f64, f64, i, N, f64), codegen


@intrinsic
def popcount(typingctx, x):
    """The number of set bits of the int64 x (one popcnt instruction)."""
    if x != types.int64:
        return None

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        ctpop = builder.module.declare_intrinsic("llvm.ctpop", [i64], ir.FunctionType(i64, [i64]))
        return builder.call(ctpop, [args[0]])

    return types.int64(types.int64), codegen


@intrinsic
def inside_chunk(typingctx, row, marks, start, threshold):
    """(mask of row[j] < threshold, mask of row[j] == threshold), bit b for column start + b, over CHUNK columns
    from start, and marks[j] = 1 where row[j] < threshold, else 0. row: contiguous 1-d float64 (threshold a
    float64) or int64 (the bits of distances, threshold as bits too); marks: contiguous 1-d int64; both hold
    the chunk (not checked). A vector compare and a store per chunk."""
    arrays = (row, marks)
    if not (all(isinstance(a, types.Array) and a.ndim == 1 and a.layout == "C" for a in arrays)
            and marks.dtype == types.int64 and row.dtype in (types.float64, types.int64)
            and threshold == row.dtype and isinstance(start, types.Integer)):
        return None
    floats = row.dtype == types.float64

    def codegen(context, builder, signature, args):
        values, marked = (context.make_array(signature.args[k])(context, builder, args[k]) for k in range(2))
        index = context.cast(builder, args[2], signature.args[2], types.intp)
        i64 = ir.IntType(64)
        element = ir.DoubleType() if floats else i64
        vector, lanes = ir.VectorType(element, CHUNK), ir.VectorType(i64, CHUNK)
        chunk = builder.load(builder.bitcast(builder.gep(values.data, [index]), vector.as_pointer()), align=8)
        splat = ir.Constant(vector, ir.Undefined)
        for lane in range(CHUNK):
            splat = builder.insert_element(splat, args[3], ir.Constant(ir.IntType(32), lane))
        if floats:
            below, tied = builder.fcmp_ordered("<", chunk, splat), builder.fcmp_ordered("==", chunk, splat)
        else:
            below, tied = builder.icmp_signed("<", chunk, splat), builder.icmp_signed("==", chunk, splat)
        target = builder.bitcast(builder.gep(marked.data, [index]), lanes.as_pointer())
        builder.store(builder.zext(below, lanes), target, align=8)
        bits = [builder.zext(builder.bitcast(m, ir.IntType(CHUNK)), i64) for m in (below, tied)]
        return context.make_tuple(builder, signature.return_type, bits)

    return types.UniTuple(types.int64, 2)(row, marks, start, threshold), codegen
