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
