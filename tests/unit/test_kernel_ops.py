"""The friction kernels' branch-free pieces (grmtool/dynamics/kernel_ops.py), compiled as
the kernels use them."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="numba not installed")


@pytest.fixture(scope="module")
def ops():
    from numba import njit
    from grmtool.dynamics import kernel_ops

    @njit
    def sel(f, a, b):
        out = np.empty_like(a)
        for i in range(a.shape[0]):
            out[i] = kernel_ops.select(f[i], a[i], b[i])
        return out

    @njit
    def le_is_zero(a, b):
        out = np.empty((2, a.shape[0]))
        for i in range(a.shape[0]):
            out[0, i] = kernel_ops.le(a[i], b[i])
            out[1, i] = kernel_ops.is_zero(a[i])
        return out
    return sel, le_is_zero


def test_select_le_is_zero(ops):
    sel, lz = ops
    f = np.array([0.0, 1.0, -0.0, 2.0, np.nan])
    a, b = np.arange(5.0), -np.arange(5.0) - 1
    assert sel(f, a, b).tolist() == [-1.0, 1.0, -3.0, 3.0, 4.0]   # NaN counts as set
    x = np.array([1.0, 2.0, 0.0, np.nan, -0.0])
    y = np.array([2.0, 1.0, 0.0, 1.0, 0.0])
    out = lz(x, y)
    assert out[0].tolist() == [1.0, 0.0, 1.0, 0.0, 1.0]
    assert out[1].tolist() == [0.0, 0.0, 1.0, 0.0, 1.0]


def test_fma_rounds_once():
    from numba import njit
    from grmtool.dynamics.kernel_ops import fma

    @njit
    def f(a, b, c):
        return fma(a, b, c), a * b + c
    e = 2.0 ** -52
    fused, twice = f(1.0 + e, 1.0 - e, -1.0)
    assert fused == -(e * e) and twice == 0.0


def _division_kernel(mode: str, d: float):
    """The lines of emit_friction._exact_div for x / d, compiled over an array."""
    from numba import njit
    from grmtool.dynamics import kernel_ops
    from grmtool.dynamics.emit_friction import _exact_div
    from grmtool.dynamics.symbolic import Writer, s
    w = Writer(mode)
    q = _exact_div(w, "(x * 1.0)", w.const(d))
    body = "\n".join("        " + ln for ln in w.lines)
    pre = "\n".join("    " + ln for ln in w.preamble())
    src = (f"def kern(xs, C, out):\n{pre}\n    for i in range(xs.shape[0]):\n"
           f"        x = xs[i]\n{body}\n        out[i] = {s(q)}\n")
    env = {"fma": kernel_ops.fma, "select": kernel_ops.select, "np": np}
    exec(src, env)
    return njit(env["kern"]), w.constants()


@pytest.mark.slow                   # compiles a kernel per mode
@pytest.mark.parametrize("mode", ["literal", "argument"])
def test_exact_division_by_a_constant_is_the_division(mode):
    """The friction round's division by a bearing diameter (a multiplication and fused
    corrections) gives x / d bit for bit, for random x over 60 decades and the specials."""
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.random(300_000) * 10.0 ** rng.integers(-30, 30, 300_000),
                        rng.integers(1, 2 ** 53, 50_000).astype(float),
                        [0.0, 1.0, 2.0, 3.0, np.inf, np.nan, 1e300, 5e-300]])
    x = np.concatenate([x, -x])
    for d in [0.03, 0.01, 0.045, 1.0, 3.0, 1.0 / 3.0, 0.0123456789, 7.77, 1e-3, 0.1]:
        kern, C = _division_kernel(mode, d)
        out = np.empty_like(x)
        kern(x, C, out)
        want = x / d
        same = (out == want) | (np.isnan(out) & np.isnan(want))
        assert same.all(), (d, x[~same][:5], out[~same][:5], want[~same][:5])


def test_prefetch_changes_nothing():
    from numba import njit
    from grmtool.dynamics.kernel_ops import prefetch_w

    @njit
    def f(O):
        for k in range(O.shape[0]):
            for j in range(0, O.shape[1], 8):
                prefetch_w(O, k, j)
        return O.sum()
    O = np.arange(64.0).reshape(4, 16)
    assert f(O) == np.arange(64.0).sum() and O.tolist() == np.arange(64.0).reshape(4, 16).tolist()


def test_tanh_is_one_beyond_the_kernels_cut():
    """The friction kernels take sign(x) for |x| >= TANH_ONE instead of tanh(x): the C
    library's (and numpy's, the reference's) tanh is exactly +-1 there."""
    import math
    from grmtool.dynamics.emit import TANH_ONE
    x = np.concatenate([np.linspace(TANH_ONE, 60.0, 20_001), [1e10, 1e300, np.inf]])
    assert all(math.tanh(v) == 1.0 and math.tanh(-v) == -1.0 for v in x)
    assert (np.tanh(x) == 1.0).all() and (np.tanh(-x) == -1.0).all()
