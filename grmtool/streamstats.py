"""Compiled one-pass reductions for the streamed summary and the load spectra (numba,
``nogil=True``; numpy fallbacks give the same quantities when numba is missing).

- :func:`block_peaks` / :func:`column_peaks`: per row of a (columns, samples) block (or
  per column of a list), the index of the largest |value| (the first, as
  :func:`numpy.argmax`) and the sum of squares (numpy's pairwise sum: a few ulps
  whatever the number of samples).
- :func:`deposit`: the bin sums of :class:`grmtool.spectra._Ldd` in one pass.
"""
from __future__ import annotations

import numpy as np

import importlib.util

HAVE_NUMBA = importlib.util.find_spec("numba") is not None

#: chunks of this many samples or more bin their spectra with the compiled pass (numba is
#: imported, and the pass compiled or loaded, the first time); shorter ones with numpy,
#: so a short run imports no numba
COMPILED_MIN_SAMPLES = 50_000
_COMPILED: dict = {}


def _deposit_kernel():
    """The compiled bin pass (numba, ``nogil=True``), made on first use."""
    fn = _COMPILED.get("deposit")
    if fn is None:
        from numba import njit

        @njit(cache=True, nogil=True)
        def _deposit(flat, wt, wq, mag, spd, x1, x2, exps, out):
            # out rows: time, revolutions, load*time, speed*time, x1*time, x2*time, then
            # revolutions * mag**p for each exponent
            for i in range(flat.shape[0]):
                b = flat[i]
                t = wt[i]
                q = wq[i]
                m = mag[i]
                out[0, b] += t
                out[1, b] += q
                out[2, b] += t * m
                out[3, b] += t * spd[i]
                out[4, b] += t * x1[i]
                out[5, b] += t * x2[i]
                for e in range(exps.shape[0]):
                    out[6 + e, b] += q * m ** exps[e]
        fn = _COMPILED["deposit"] = _deposit
    return fn


def _peak_and_sumsq(y: np.ndarray) -> tuple[int, float]:
    """(index of the first largest |y|, Σ y²) of one column: numpy's SIMD max/min and
    pairwise sum (a few ulps whatever the length), the argmax pass only on the column's
    largest |value|."""
    hi, lo = float(y.max()), float(y.min())
    top = max(hi, -lo)
    k = int(np.argmax(np.abs(y) == top))
    return k, float(np.add.reduce(np.square(y)))


def block_peaks(block: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(index of max |value| per row, sum of squares per row) of a (C, N) block."""
    return column_peaks(list(block))


def column_peaks(columns: list) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`block_peaks` for a list of 1-D arrays (no block copied)."""
    k = np.empty(len(columns), np.int64)
    s = np.empty(len(columns))
    for c, y in enumerate(columns):
        k[c], s[c] = _peak_and_sumsq(np.asarray(y, dtype=np.float64))
    return k, s


def deposit(flat, wt, wq, mag, spd, x1, x2, exps, out) -> None:
    """Add one chunk's weights to the bin sums ``out`` (6 + len(exps), bins)."""
    if HAVE_NUMBA and flat.shape[0] >= COMPILED_MIN_SAMPLES:
        _deposit_kernel()(flat, wt, wq, mag, spd, x1, x2, np.asarray(exps, dtype=np.float64),
                          out)
        return
    size = out.shape[1]
    for row, w in enumerate((wt, wq, wt * mag, wt * spd, wt * x1, wt * x2)):
        out[row] += np.bincount(flat, w, minlength=size)
    for e, p in enumerate(exps):
        out[6 + e] += np.bincount(flat, wq * mag ** p, minlength=size)
