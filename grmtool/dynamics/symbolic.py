"""The symbolic writer of the generated kernels (:mod:`.emit`): expressions as strings
of Python source, constants folded exactly, and the lines that name them.

A value is a :data:`Sym`: a float (a constant known when the source is written) or a
string (an expression, or the name of one). The model's constants enter through
:meth:`Writer.const`, in one of two modes:

- ``"literal"``: the number itself, a float, so that a product with 0 is left out, a
  product with 1 is the other factor, and a sum with 0 is the other term (exact in IEEE
  arithmetic for finite values);
- ``"argument"``: a name ``k_<i>`` read from the kernel's constants argument ``C[i]``
  before the sample loop, except the constants that are exactly 0 or ±1, which stay
  floats and fold as above. The source then depends only on the mechanism's topology
  and on which of its constants are 0 or ±1 (its *pattern*, e.g. a centre of mass on
  the axis, an identity rotation), not on the other values, and one compiled kernel
  serves every mechanism of that topology and pattern (:func:`.fastmodel.topology_key`).
  The operations are those of the literal mode but for products and sums of two
  constants, which the literal mode works out when it writes the source (the same IEEE
  operation either way), so both modes give the same numbers.

Sums are written left to right, ``((t0 + t1) + t2) + ...``, as the numpy reference adds.
"""
from __future__ import annotations

import numpy as np

Sym = float | str        # a constant, or an expression of the sample
FOLDED = (0.0, 1.0, -1.0)  # the constants that stay floats in the argument mode


def fmt(c: float) -> str:
    r = repr(float(c))
    return f"({r})" if r.startswith("-") else r


def s(a: Sym) -> str:
    """``a`` as source text."""
    return fmt(a) if isinstance(a, float) else a


class Writer:
    """The lines of a kernel's sample loop, and its model constants (see the module)."""

    def __init__(self, mode: str = "literal"):
        if mode not in ("literal", "argument"):
            raise ValueError(f"unknown constants mode {mode!r}")
        self.mode = mode
        self.lines: list[str] = []
        self.count = 0
        self.values: list[float] = []      # argument mode: C, in the order of the names
        self.pad = ""                      # indentation of the lines (inside a loop)
        self.reciprocals: dict[str, str] = {}   # argument mode: 1/k_i, once before the loop

    def let(self, e: Sym, hint: str = "v") -> Sym:
        """A name for expression ``e`` (constants and names are returned as they are)."""
        if isinstance(e, float) or e.isidentifier():
            return e
        self.count += 1
        name = f"{hint}_{self.count}"
        self.lines.append(f"{self.pad}{name} = {e}")
        return name

    def lets(self, es, hint: str = "v") -> list[Sym]:
        return [self.let(e, hint) for e in es]

    def const(self, value) -> Sym:
        """One model constant: the float (literal mode) or the name of ``C[i]``."""
        v = float(value)
        if self.mode == "literal" or v in FOLDED:
            return v
        self.values.append(v)
        return f"k_{len(self.values) - 1}"

    def consts(self, a) -> list[Sym]:
        """The model constants of array ``a``, flattened (row-major)."""
        return [self.const(x) for x in np.asarray(a, dtype=float).ravel()]

    def reciprocal(self, name: str) -> str:
        """The name of ``1.0 / name`` for a constant's name (argument mode), computed
        once before the sample loop."""
        if name not in self.reciprocals:
            self.reciprocals[name] = f"rc{name}"
        return self.reciprocals[name]

    def preamble(self) -> list[str]:
        """The lines before the sample loop: each constant read into a local variable
        once (so that the loop holds no load LLVM must prove free of aliasing), and the
        reciprocals asked for (:meth:`reciprocal`)."""
        return ([f"k_{i} = C[{i}]" for i in range(len(self.values))]
                + [f"{r} = 1.0 / {k}" for k, r in self.reciprocals.items()])

    def constants(self) -> np.ndarray:
        """The argument C of the kernel (argument mode; empty in literal mode)."""
        return np.array(self.values, dtype=np.float64)


def mul(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a * b
    if isinstance(a, float):
        a, b = b, a
    if isinstance(b, float):
        if b == 0.0:
            return 0.0
        if b == 1.0:
            return a
        if b == -1.0:
            return neg(a)
        return f"({a} * {fmt(b)})"
    return f"({a} * {b})"


def neg(a: Sym) -> Sym:
    return -a if isinstance(a, float) else f"(-{a})"


def add(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a + b
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return b
    return f"({s(a)} + {s(b)})"


def sub(a: Sym, b: Sym) -> Sym:
    if isinstance(a, float) and isinstance(b, float):
        return a - b
    if isinstance(b, float) and b == 0.0:
        return a
    if isinstance(a, float) and a == 0.0:
        return neg(b)
    return f"({s(a)} - {s(b)})"


def total(*terms: Sym) -> Sym:
    """``((t0 + t1) + t2) + ...``, left to right."""
    acc: Sym = 0.0
    first = True
    for t in terms:
        acc = t if first else add(acc, t)
        first = False
    return acc


def dot(a, b) -> Sym:
    return total(*(mul(x, y) for x, y in zip(a, b)))


def cross(a, b) -> list[Sym]:
    return [sub(mul(a[1], b[2]), mul(a[2], b[1])),
            sub(mul(a[2], b[0]), mul(a[0], b[2])),
            sub(mul(a[0], b[1]), mul(a[1], b[0]))]


def vadd(a, b):
    return [add(x, y) for x, y in zip(a, b)]


def vsub(a, b):
    return [sub(x, y) for x, y in zip(a, b)]


def matvec(R, v):
    """R (row-major 9) times v."""
    return [dot(R[3 * r:3 * r + 3], v) for r in range(3)]


def matTvec(R, v):
    return [dot((R[c], R[3 + c], R[6 + c]), v) for c in range(3)]


def col(R, c):
    return [R[c], R[3 + c], R[6 + c]]
