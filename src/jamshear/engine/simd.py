"""Four-lane double vectors for the kernel's scalar pair passes, from numba.

numba's scalar code gives LLVM no way to load a particle's packed row (4 or 8 doubles)
in one instruction or to store four pairs' values at once, and numba builds without
LLVM's SLP vectoriser; the gather and scatter passes were bound by their count of
scalar loads and stores (docs/performance.md). These intrinsics emit LLVM's
``<4 x double>`` operations directly: unaligned row loads and stores, lane-wise
arithmetic, a 4 x 4 transpose and lane blends.

Every arithmetic operation is the IEEE operation of each lane (no fast-math flags, so
no re-association or FMA contraction): a vector expression gives the bits of the same
scalar expression lane by lane, on every x86-64 CPU (LLVM splits the vectors into SSE
halves where AVX is absent). The caller owns the bounds: the loads and stores do no
checks, like numba's array indexing with ``boundscheck`` off.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.datamodel import models, register_default
from numba.extending import intrinsic

__all__ = [
    "any_not_le",
    "blend_first",
    "lane",
    "load4",
    "select_gt",
    "splat4",
    "store4",
    "transpose4",
    "vadd",
    "vdiv",
    "vmul",
    "vneg",
    "vsqrt",
    "vsub",
]

_F64 = ir.DoubleType()
_V4 = ir.VectorType(_F64, 4)
_I32 = ir.IntType(32)


class Vec4Type(types.Type):
    """numba's type of an LLVM ``<4 x double>`` value (a register, not an array)."""

    def __init__(self) -> None:
        super().__init__(name="Vec4")


#: the one instance of :class:`Vec4Type`
vec4 = Vec4Type()


@register_default(Vec4Type)
class _Vec4Model(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, _V4)


def _pointer(context, builder, arrty, arr, index, indexty):
    """Pointer to ``arr[index]`` of a contiguous 1-d float64 array, as ``<4 x double>*``."""
    ary = context.make_array(arrty)(context, builder, arr)
    index = context.cast(builder, index, indexty, types.intp)
    ptr = cgutils.get_item_pointer(context, builder, arrty, ary, [index], wraparound=False)
    return builder.bitcast(ptr, _V4.as_pointer())


def _check_array(arr) -> None:
    if not (isinstance(arr, types.Array) and arr.ndim == 1 and arr.dtype == types.float64):
        raise TypeError(f"expected a 1-d float64 array, got {arr}")
    if arr.layout != "C":
        raise TypeError(f"expected a contiguous array, got layout {arr.layout}")


def _check_index(index) -> None:
    if not isinstance(index, types.Integer):
        raise TypeError(f"expected an integer index, got {index}")


@intrinsic
def load4(typingctx, arr, index):
    """``arr[index : index + 4]`` as one unaligned vector load."""
    _check_array(arr)
    _check_index(index)

    def codegen(context, builder, sig, args):
        ptr = _pointer(context, builder, sig.args[0], args[0], args[1], sig.args[1])
        return builder.load(ptr, align=8)

    return vec4(arr, index), codegen


@intrinsic
def store4(typingctx, arr, index, v):
    """``arr[index : index + 4] = v`` as one unaligned vector store."""
    _check_array(arr)
    _check_index(index)

    def codegen(context, builder, sig, args):
        ptr = _pointer(context, builder, sig.args[0], args[0], args[1], sig.args[1])
        builder.store(args[2], ptr, align=8)
        return context.get_dummy_value()

    return types.none(arr, index, vec4), codegen


@intrinsic
def splat4(typingctx, a):
    """The vector (a, a, a, a)."""

    def codegen(context, builder, sig, args):
        x = context.cast(builder, args[0], sig.args[0], types.float64)
        v = builder.insert_element(ir.Constant(_V4, ir.Undefined), x, _I32(0))
        return builder.shuffle_vector(v, v, ir.Constant(ir.VectorType(_I32, 4), [0, 0, 0, 0]))

    return vec4(a), codegen


def _binary(op):
    @intrinsic
    def fn(typingctx, a, b):
        def codegen(context, builder, sig, args):
            return getattr(builder, op)(args[0], args[1])

        return vec4(vec4, vec4), codegen

    return fn


#: lane-wise a + b, a - b, a * b, a / b (IEEE, no fast-math flags)
vadd = _binary("fadd")
vsub = _binary("fsub")
vmul = _binary("fmul")
vdiv = _binary("fdiv")


@intrinsic
def vneg(typingctx, a):
    """Lane-wise -a (exact: the sign bit flipped)."""

    def codegen(context, builder, sig, args):
        return builder.fneg(args[0])

    return vec4(vec4), codegen


@intrinsic
def vsqrt(typingctx, a):
    """Lane-wise correctly rounded square root (``llvm.sqrt.v4f64``)."""

    def codegen(context, builder, sig, args):
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(_V4, [_V4]), "llvm.sqrt.v4f64"
        )
        return builder.call(fn, [args[0]])

    return vec4(vec4), codegen


@intrinsic
def select_gt(typingctx, a, b, x, y):
    """Lane-wise ``x if a > b else y`` (an ordered compare: a NaN lane selects y)."""

    def codegen(context, builder, sig, args):
        mask = builder.fcmp_ordered(">", args[0], args[1])
        return builder.select(mask, args[2], args[3])

    return vec4(vec4, vec4, vec4, vec4), codegen


@intrinsic
def any_not_le(typingctx, a, b):
    """Whether any lane has ``not (a <= b)`` (a greater, or either a NaN)."""

    def codegen(context, builder, sig, args):
        mask = builder.fcmp_unordered(">", args[0], args[1])
        bits = builder.bitcast(mask, ir.IntType(4))
        return builder.icmp_unsigned("!=", bits, ir.IntType(4)(0))

    return types.boolean(vec4, vec4), codegen


@intrinsic
def blend_first(typingctx, a, b):
    """(a[0], b[1], b[2], b[3]): lane 0 of a, the others of b."""

    def codegen(context, builder, sig, args):
        idx = ir.Constant(ir.VectorType(_I32, 4), [0, 5, 6, 7])
        return builder.shuffle_vector(args[0], args[1], idx)

    return vec4(vec4, vec4), codegen


@intrinsic
def transpose4(typingctx, a, b, c, d):
    """The 4 x 4 transpose of the rows a, b, c, d: returns the columns
    ((a0, b0, c0, d0), (a1, b1, c1, d1), (a2, ...), (a3, ...)) (shuffles only)."""
    ret = types.UniTuple(vec4, 4)

    def codegen(context, builder, sig, args):
        a, b, c, d = args
        v4i = ir.VectorType(_I32, 4)
        # (a0 b0 a2 b2), (a1 b1 a3 b3), (c0 d0 c2 d2), (c1 d1 c3 d3)
        ab02 = builder.shuffle_vector(a, b, ir.Constant(v4i, [0, 4, 2, 6]))
        ab13 = builder.shuffle_vector(a, b, ir.Constant(v4i, [1, 5, 3, 7]))
        cd02 = builder.shuffle_vector(c, d, ir.Constant(v4i, [0, 4, 2, 6]))
        cd13 = builder.shuffle_vector(c, d, ir.Constant(v4i, [1, 5, 3, 7]))
        col0 = builder.shuffle_vector(ab02, cd02, ir.Constant(v4i, [0, 1, 4, 5]))
        col2 = builder.shuffle_vector(ab02, cd02, ir.Constant(v4i, [2, 3, 6, 7]))
        col1 = builder.shuffle_vector(ab13, cd13, ir.Constant(v4i, [0, 1, 4, 5]))
        col3 = builder.shuffle_vector(ab13, cd13, ir.Constant(v4i, [2, 3, 6, 7]))
        return context.make_tuple(builder, ret, [col0, col1, col2, col3])

    return ret(vec4, vec4, vec4, vec4), codegen


@intrinsic
def lane(typingctx, v, k):
    """Lane k of v (k an integer; a constant k compiles to one extract)."""
    if not isinstance(k, types.Integer):
        raise TypeError(f"lane(v, k): k must be an integer, got {k}")

    def codegen(context, builder, sig, args):
        idx = context.cast(builder, args[1], sig.args[1], types.int32)
        return builder.extract_element(args[0], idx)

    return types.float64(vec4, k), codegen
