"""The friction kernels' branch-free pieces (grmtool/dynamics/kernel_ops.py, the tanh of
grmtool/dynamics/emit.py tanh_lines) against numpy, compiled as the kernels use them."""
from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from grmtool.dynamics.emit import tanh_lines

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="numba not installed")


@pytest.fixture(scope="module")
def ops():
    from numba import njit
    from grmtool.dynamics import kernel_ops
    body = "\n".join("        " + ln for ln in tanh_lines("x_", "y[i]"))
    src = ("def tanh_loop(x, y):\n    for i in range(x.shape[0]):\n        x_ = x[i]\n"
           f"{body}\n")
    ns = {"np": np, **{k: getattr(kernel_ops, k) for k in kernel_ops.__all__}}
    exec(src, ns)

    @njit
    def sel(f, a, b):
        out = np.empty_like(a)
        for i in range(a.shape[0]):
            out[i] = kernel_ops.select(f[i], a[i], b[i])
        return out

    @njit
    def le_zero_pow2(a, b, k):
        out = np.empty((3, a.shape[0]))
        for i in range(a.shape[0]):
            out[0, i] = kernel_ops.le(a[i], b[i])
            out[1, i] = kernel_ops.is_zero(a[i])
            out[2, i] = kernel_ops.pow2(k[i])
        return out
    return njit(ns["tanh_loop"]), sel, le_zero_pow2


def test_tanh_within_a_few_ulps_of_numpy(ops):
    tanh_loop = ops[0]
    rng = np.random.default_rng(4)
    x = np.concatenate([rng.normal(size=20000) * s for s in (1e-6, 1e-2, 1.0, 4.0, 30.0)]
                       + [np.array([0.0, -0.0, 22.0, -22.0, 21.99, 19.07, 1e-300, -1e-300,
                                    np.inf, -np.inf, 700.0])])
    y = np.empty_like(x)
    tanh_loop(x, y)
    ref = np.tanh(x)
    assert np.abs(y - ref).max() <= 2.3e-16            # absolute: the friction factor
    assert np.all(np.sign(y) == np.sign(ref)) and np.all(np.abs(y) <= 1.0)
    assert np.all(y[np.abs(x) >= 22.0] == np.sign(x[np.abs(x) >= 22.0]))
    nz = ref != 0                                      # measured: at most 3 ulps
    assert np.all(np.abs(y - ref)[nz] <= 4 * np.spacing(np.abs(ref[nz])))
    assert np.all(y[~nz] == 0.0)
    y1 = np.empty(1)
    tanh_loop(np.array([np.nan]), y1)
    assert np.isnan(y1[0])


def test_select_le_is_zero_pow2(ops):
    _, sel, lzp = ops
    f = np.array([0.0, 1.0, -0.0, 2.0, np.nan])
    a, b = np.arange(5.0), -np.arange(5.0) - 1
    assert sel(f, a, b).tolist() == [-1.0, 1.0, -3.0, 3.0, 4.0]   # NaN counts as set
    x = np.array([1.0, 2.0, 0.0, np.nan, -0.0])
    y = np.array([2.0, 1.0, 0.0, 1.0, 0.0])
    k = np.array([0.0, -3.0, 10.0, -64.0, 1.0])
    out = lzp(x, y, k)
    assert out[0].tolist() == [1.0, 0.0, 1.0, 0.0, 1.0]
    assert out[1].tolist() == [0.0, 0.0, 1.0, 0.0, 1.0]
    assert out[2].tolist() == [1.0, 0.125, 1024.0, 2.0 ** -64, 2.0]
