"""Operations the generated kernels (:mod:`.emit`) call that numba's Python has no
branch-free form of. Imported by a kernel's module only (it imports numba).

``select(flag, a, b)``: ``a`` where ``flag != 0``, else ``b`` (floats), one LLVM
``select``; ``le(a, b)``: 1.0 where ``a <= b``, else 0.0; ``is_zero(a)``: 1 where
``a == 0``, else 0 (an integer, to count). Python's ``a if c else b`` is a branch in numba's IR: two more blocks per
use, and numba's compile passes (its SSA reconstruction, the liveness of every
variable) cost per block times per variable; a friction kernel's round selects a few
dozen values (:func:`.emit._blocked`).
"""
from __future__ import annotations

from numba import types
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


__all__ = ["is_zero", "le", "select"]
