"""Operations the generated kernels (:mod:`.emit`) call that numba's Python has no
branch-free form of. Imported by a kernel's module only (it imports numba).

``select(flag, a, b)``: ``a`` where ``flag != 0``, else ``b`` (floats), one LLVM
``select``; ``le(a, b)``: 1.0 where ``a <= b``, else 0.0; ``is_zero(a)``: 1 where
``a == 0``, else 0 (an integer, to count). Python's ``a if c else b`` is a branch in numba's IR: two more blocks per
use, and numba's compile passes (its SSA reconstruction, the liveness of every
variable) cost per block times per variable; a friction kernel's round selects a few
dozen values (:func:`.emit._blocked`).

``fma(a, b, c)``: ``a * b + c`` rounded once (the exact division by a constant of
:func:`.emit_friction._exact_div`); ``prefetch_w(O, i, j)``: a hint that ``O[i, j]``'s
cache line is about to be written (no effect on any value).
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def select(typingctx, flag, a, b):
    if not (flag == types.float64 and a == types.float64 and b == types.float64):
        return None

    def codegen(context, builder, sig, args):
        f, x, y = args
        return builder.select(builder.fcmp_unordered("!=", f, f.type(0.0)), x, y)
    return types.float64(flag, a, b), codegen


@intrinsic
def le(typingctx, a, b):
    if not (a == types.float64 and b == types.float64):
        return None

    def codegen(context, builder, sig, args):
        x, y = args
        return builder.uitofp(builder.fcmp_ordered("<=", x, y), x.type)
    return types.float64(a, b), codegen


@intrinsic
def is_zero(typingctx, a):
    if a != types.float64:
        return None

    def codegen(context, builder, sig, args):
        (x,) = args
        return builder.zext(builder.fcmp_ordered("==", x, x.type(0.0)), context.get_value_type(types.int64))
    return types.int64(a), codegen


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (LLVM's ``fma``; a vector instruction where the loop is
    vectorised)."""
    if not (a == types.float64 and b == types.float64 and c == types.float64):
        return None

    def codegen(context, builder, sig, args):
        f64 = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(f64, [f64] * 3),
                                            "llvm.fma.f64")
        return builder.call(fn, list(args))
    return types.float64(a, b, c), codegen


@intrinsic
def prefetch_w(typingctx, arr, i, j):
    """A hint: the cache line of ``arr[i, j]`` (a 2-d array) is about to be written
    (LLVM's ``prefetch``, no effect on the values; an address beyond the array is no
    fault)."""
    if not (isinstance(arr, types.Array) and arr.ndim == 2 and isinstance(i, types.Integer)
            and isinstance(j, types.Integer)):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ii = context.cast(builder, args[1], sig.args[1], types.intp)
        jj = context.cast(builder, args[2], sig.args[2], types.intp)
        ptr = cgutils.get_item_pointer2(context, builder, data=ary.data,
                                        shape=cgutils.unpack_tuple(builder, ary.shape),
                                        strides=cgutils.unpack_tuple(builder, ary.strides),
                                        layout=aryty.layout, inds=[ii, jj], wraparound=False,
                                        boundscheck=False)
        i8p, i32 = ir.IntType(8).as_pointer(), ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32]), "llvm.prefetch.p0")
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(1), i32(3), i32(1)])
        return context.get_dummy_value()
    return types.void(arr, i, j), codegen


__all__ = ["fma", "is_zero", "le", "prefetch_w", "select"]
