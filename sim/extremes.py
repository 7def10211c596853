"""The few largest of a row's marked entries and the few smallest of its others, in one pass of SIMD lanes.

The n nearest neighbours of a sheep change little from one step to the next: last step's n (the marked
entries of its row) are this step's but for the few that swapped with the nearest of the others. So the three
largest distances of the marked and the three smallest of the rest settle the threshold of up to two swaps
(sim.world._swapped_threshold) in one pass with no branch, where a search walks from a guess with a pass and a
branch that the predictor misses per step of the walk.

numba does not vectorise the recurrence that keeps three largest (it is no reduction LLVM knows), and left to
itself keeps four lanes in scalar registers, so the pass is written as LLVM IR on vectors of LANES doubles
(near_extremes): each lane keeps its own three of the entries it sees, and the lanes are merged at the end.
"""

from __future__ import annotations

import math

from llvmlite import ir
from numba import types
from numba.extending import intrinsic

# Doubles per vector of the pass: one AVX2 register (half of an AVX-512 one). A row is whole vectors.
LANES = 4
# Below every distance (distances are >= +0.0) and above every one (a clean row holds no infinity apart
# from the sheep itself and the padding, which are never marked): the values of an empty place.
NONE_MARKED = -1.0
NONE_OTHER = math.inf

_f64, _i64, _i32 = ir.DoubleType(), ir.IntType(64), ir.IntType(32)
_vf, _vi = ir.VectorType(_f64, LANES), ir.VectorType(_i64, LANES)


def _splat(value, vector):
    return ir.Constant(vector, [ir.Constant(vector.element, value)] * LANES)


def _max(b, x, y):
    # select(x > y, x, y): the x86 back end makes it one maxpd (this is its exact meaning, NaN aside)
    return b.select(b.fcmp_ordered(">", x, y), x, y)


def _min(b, x, y):
    return b.select(b.fcmp_ordered("<", x, y), x, y)


def _keep_three(b, big, small, top, x):
    """The three largest (big=_max, small=_min: for the smallest the other way round) of top (t1 >= t2 >= t3,
    by lane) and x: multiple copies of a value count as many places."""
    t1, t2, t3 = top
    return big(b, t1, x), big(b, t2, small(b, t1, x)), big(b, t3, small(b, t2, x))


def _merge_three(b, big, small, a, c):
    """The three largest of two sorted triples a and c (by lane): the k-th largest of their union is the
    largest over i + j = k of min(a_i, c_j), with a_0 = c_0 beyond every value."""
    a1, a2, a3 = a
    c1, c2, c3 = c
    return (big(b, a1, c1),
            big(b, big(b, a2, c2), small(b, a1, c1)),
            big(b, big(b, a3, c3), big(b, small(b, a1, c2), small(b, a2, c1))))


def _halves(b, value, width):
    """The upper half of the lanes below `width` moved down, as a vector of the same length."""
    mask = [ir.Constant(_i32, width // 2 + k if k < width // 2 else k) for k in range(LANES)]
    return b.shuffle_vector(value, value, ir.Constant(ir.VectorType(_i32, LANES), mask))


@intrinsic
def near_extremes(typingctx, row, marks):
    """(how many entries are marked, the three largest marked values p1 >= p2 >= p3, the three smallest others
    o1 <= o2 <= o3) of a contiguous float64 row and its int64 marks (nonzero: marked), both a whole number of
    LANES long (not checked). An empty place is NONE_MARKED or NONE_OTHER. Exact: only compares and selects."""
    if not (isinstance(row, types.Array) and row.dtype == types.float64 and row.ndim == 1 and row.layout == "C"
            and isinstance(marks, types.Array) and marks.dtype == types.int64 and marks.ndim == 1
            and marks.layout == "C"):
        return None
    result = types.Tuple((types.int64,) + (types.float64,) * 6)

    def codegen(context, builder, signature, args):
        values = context.make_array(signature.args[0])(context, builder, args[0])
        marked = context.make_array(signature.args[1])(context, builder, args[1])
        width = builder.extract_value(values.shape, 0)
        entry = builder.basic_block
        loop = builder.append_basic_block("extremes.loop")
        done = builder.append_basic_block("extremes.done")
        empty = builder.icmp_signed("<=", width, ir.Constant(_i64, 0))
        builder.cbranch(empty, done, loop)

        builder.position_at_end(loop)
        at = builder.phi(_i64)
        count = builder.phi(_vi)
        top = [builder.phi(_vf) for _ in range(3)]
        low = [builder.phi(_vf) for _ in range(3)]
        x = builder.load(builder.bitcast(builder.gep(values.data, [at]), _vf.as_pointer()), align=8)
        m = builder.load(builder.bitcast(builder.gep(marked.data, [at]), _vi.as_pointer()), align=8)
        was = builder.icmp_signed("!=", m, _splat(0, _vi))
        new_count = builder.add(count, builder.zext(was, _vi))
        new_top = _keep_three(builder, _max, _min, top, builder.select(was, x, _splat(NONE_MARKED, _vf)))
        new_low = _keep_three(builder, _min, _max, low, builder.select(was, _splat(NONE_OTHER, _vf), x))
        step = builder.add(at, ir.Constant(_i64, LANES))
        builder.cbranch(builder.icmp_signed("<", step, width), loop, done)
        start = [(_splat(0, _vi), count)] + [(_splat(NONE_MARKED, _vf), t) for t in top] + \
                [(_splat(NONE_OTHER, _vf), o) for o in low]
        ends = [new_count] + list(new_top) + list(new_low)
        at.add_incoming(ir.Constant(_i64, 0), entry)
        at.add_incoming(step, loop)
        for (first, phi), last in zip(start, ends):
            phi.add_incoming(first, entry)
            phi.add_incoming(last, loop)

        builder.position_at_end(done)
        # the lanes' last values, or the empty places for an empty row
        finals = []
        for (first, _), last in zip(start, ends):
            phi = builder.phi(last.type)
            phi.add_incoming(first, entry)
            phi.add_incoming(last, loop)
            finals.append(phi)
        count, top, low = finals[0], finals[1:4], finals[4:7]
        lanes = LANES
        while lanes > 1:  # fold the upper half of the lanes onto the lower
            top = _merge_three(builder, _max, _min, top, [_halves(builder, t, lanes) for t in top])
            low = _merge_three(builder, _min, _max, low, [_halves(builder, o, lanes) for o in low])
            count = builder.add(count, _halves(builder, count, lanes))
            lanes //= 2
        lane0 = ir.Constant(_i32, 0)
        out = [builder.extract_element(count, lane0)] + [builder.extract_element(v, lane0) for v in top + low]
        return context.make_tuple(builder, signature.return_type, out)

    return result(row, marks), codegen
