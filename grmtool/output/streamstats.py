"""Compiled one-pass reductions for the streamed summary and the load spectra (numba,
``nogil=True``, machine code cached: :mod:`grmtool.output.streamkernels`, imported only for
chunks of ``COMPILED_MIN_SAMPLES`` / ``FUSED_MIN_SAMPLES`` or more, so that a short run
imports no numba; numpy fallbacks give the same quantities when numba is missing).

- :func:`block_peaks` / :func:`column_peaks`: per row of a (columns, samples) block (or
  per column of a list), the index of the largest |value| (the first, as
  :func:`numpy.argmax`) and the sum of squares (numpy's pairwise sum: a few ulps
  whatever the number of samples).
- :func:`peaks_of`: the same, with the bearing magnitudes √(x² + y²), in one compiled
  pass per column (numpy's numbers to the bit; the C library's hypot, by a port of
  glibc's algorithm where :func:`hypot_port_ok`).
- :func:`deposit`: the bin sums of :class:`grmtool.output.ldd._Ldd` in one pass (the
  spectra's whole per-part pass is :func:`grmtool.output.streamkernels._ldd_chunk`).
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
    """The compiled bin pass (numba, ``nogil=True``; :mod:`grmtool.output.streamkernels`),
    imported on first use."""
    fn = _COMPILED.get("deposit")
    if fn is None:
        from .streamkernels import _deposit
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


# ---------------------------------------------------------------- fused peaks over rows
#: a chunk this long or longer takes the compiled pass of :func:`row_peaks`
FUSED_MIN_SAMPLES = 50_000
PLAIN, HYPOT = 0, 1


def _fused_kernel():
    """The compiled peaks-and-sums pass over rows of one (K, N) array (numba, nogil).

    Task c is row ``a`` (kind PLAIN) or √(row a² + row b²) (kind HYPOT, by ``math.hypot``,
    the C library's hypot that ``np.hypot`` calls too, written to row ``tasks[c, 3]`` of
    ``H``). Per task: the first index of the
    largest |value|, that |value|, and Σ value² summed in exactly the order of numpy's
    pairwise sum (``np.add.reduce``: blocks of 128 in 8 partial sums, halves rounded to a
    multiple of 8), so the sums are numpy's to the bit. ``bad[c]`` is set when a value is
    NaN (the caller then takes the numpy path for that task)."""
    fn = _COMPILED.get("fused")
    if fn is None:
        from .streamkernels import _fused
        fn = _COMPILED["fused"] = _fused
    return fn


def hypot_sample(n: int = 200_000, seed: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Pairs that exercise every branch of a hypot: random magnitudes over the whole
    double range, ratios about 2^-54, equal, zero, signed zero, subnormal, huge, NaN and
    infinite values."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=n) * 10.0 ** rng.uniform(-8, 8, n)
    y = x * 10.0 ** rng.uniform(-20, 1, n) * rng.choice([-1.0, 1.0], n)
    wide = n // 8
    x[:wide] = np.ldexp(rng.uniform(0.5, 1, wide), rng.integers(-1074, 1024, wide))
    y[:wide] = np.ldexp(rng.uniform(0.5, 1, wide), rng.integers(-1074, 1024, wide))
    near = slice(wide, 2 * wide)
    y[near] = x[near] * 2.0 ** -54 * rng.uniform(0.5, 2.0, wide)
    special = np.array([0.0, -0.0, 1.0, -1.0, 5e-324, 2.0 ** -511, 2.0 ** 511, 1.7e308,
                        np.inf, -np.inf, np.nan, 3.0, 4.0])
    sx, sy = np.meshgrid(special, special)
    x = np.concatenate([x, sx.ravel(), y[:1000]])
    y = np.concatenate([y, sy.ravel(), y[:1000]])
    return x, y


def hypot_port_ok() -> bool:
    """Whether the compiled hypot (glibc's algorithm, :mod:`grmtool.output.streamkernels`) gives
    this process's C library ``hypot`` (``np.hypot``) to the bit on :func:`hypot_sample`;
    checked once per process. If not (another C library), the C library's own is called."""
    ok = _COMPILED.get("hypot_ok")
    if ok is None:
        from .streamkernels import _hypot_row
        x, y = hypot_sample()
        h = np.empty_like(x)
        _hypot_row(x, y, h)
        with np.errstate(all="ignore"):
            ref = np.hypot(x, y)
        ok = bool(np.array_equal(h.view(np.uint64), ref.view(np.uint64))
                  or (np.array_equal(np.isnan(h), np.isnan(ref))
                      and np.array_equal(h[~np.isnan(h)].view(np.uint64),
                                         ref[~np.isnan(ref)].view(np.uint64))))
        _COMPILED["hypot_ok"] = ok
    return ok


def _row_of(a, base) -> int:
    """The row of the C-contiguous (K, N) ``base`` that 1-D ``a`` is, else -1."""
    if not (isinstance(a, np.ndarray) and a.ndim == 1 and a.dtype == np.float64
            and a.shape[0] == base.shape[1] and a.strides == (8,) and a.base is base):
        return -1
    offset = a.__array_interface__["data"][0] - base.__array_interface__["data"][0]
    row_bytes = base.shape[1] * 8
    if offset < 0 or offset % row_bytes:
        return -1
    row = offset // row_bytes
    return row if row < base.shape[0] else -1


def peaks_of(specs: list, n_threads: int | None = None, hypot_out: np.ndarray | None = None):
    """(index of the first largest |value|, that |value|, Σ value², hypot columns) of each
    spec: ``(y,)`` a column, ``(x, y)`` the column √(x² + y²). Columns that are rows of
    one (K, N) array (the generated kernel's outputs) of a long chunk take one compiled
    pass per thread (the specs split between the threads), other long contiguous columns
    the same pass one by one; the others numpy's. Both give
    the same numbers to the bit (numpy's pairwise sum, the C library's hypot;
    tests/unit/test_streamstats.py). The hypot columns are returned ({spec index: array};
    in rows of ``hypot_out``, (number of hypot specs, N), when given and used). A plain
    spec of a row that an earlier plain spec has is not passed again (the same numbers:
    a bearing's axial |fz| and its fz)."""
    C = len(specs)
    k = np.zeros(C, np.int64)
    peak = np.zeros(C)
    sumsq = np.zeros(C)
    made: dict[int, np.ndarray] = {}
    base = None
    if HAVE_NUMBA and C:
        b = getattr(specs[0][0], "base", None)
        if (isinstance(b, np.ndarray) and b.ndim == 2 and b.dtype == np.float64
                and b.flags.c_contiguous and b.shape[1] >= FUSED_MIN_SAMPLES):
            base = b
    tasks, fused, rest = [], [], []
    n_h = sum(1 for spec in specs if len(spec) == 2)
    plain_of_row: dict[int, int] = {}   # a row's first plain spec
    same: dict[int, int] = {}           # a plain spec of a row already taken: that spec
    for c, spec in enumerate(specs):
        rows = [_row_of(a, base) for a in spec] if base is not None else [-1]
        if min(rows) >= 0:
            if len(spec) == 1 and rows[0] in plain_of_row:
                same[c] = plain_of_row[rows[0]]     # (a bearing's axial |fz|: fz's numbers)
                continue
            if len(spec) == 1:
                plain_of_row[rows[0]] = c
            tasks.append((PLAIN if len(spec) == 1 else HYPOT, rows[0], rows[-1], 0))
            fused.append(c)
        else:
            rest.append(c)
    if fused:
        t = np.array(tasks, np.int64)
        hyp = np.flatnonzero(t[:, 0] == HYPOT)
        t[hyp, 3] = np.arange(hyp.size)
        N = base.shape[1]
        H = hypot_out if (hypot_out is not None and hypot_out.shape == (n_h, N)
                          and n_h == hyp.size) else np.empty((max(hyp.size, 1), N))
        kk = np.empty(len(t), np.int64)
        pp = np.empty(len(t))
        ss = np.empty(len(t))
        bad = np.zeros(len(t), np.bool_)
        kernel = _fused_kernel()
        port = hypot_port_ok()
        from ..dynamics.parallel import _pool, split, threads
        n = max(1, min(n_threads or threads(), len(t)))
        # the threads' shares balanced by cost (a hypot column ~ 4 plain ones)
        cost = np.where(t[:, 0] == HYPOT, 4.0, 1.0)
        order = np.argsort(-cost, kind="stable")
        t, cost = t[order], cost[order]
        fused = [fused[i] for i in order]
        parts = _balanced(cost, n)
        if len(parts) == 1:
            kernel(base, t, 0, len(t), kk, pp, ss, bad, H, port)
        else:
            list(_pool(len(parts)).map(
                lambda sl: kernel(base, t, sl.start, sl.stop, kk, pp, ss, bad, H, port), parts))
        for j, c in enumerate(fused):
            if t[j, 0] == HYPOT:
                made[c] = H[t[j, 3]]
            if bad[j]:
                rest.append(c)             # a NaN: numpy's answer, whatever it is
            else:
                k[c], peak[c], sumsq[c] = kk[j], pp[j], ss[j]
    # plain columns of their own (a product such as the motor power), long and
    # contiguous: the same compiled pass, one column at a time
    loose = [c for c in rest if len(specs[c]) == 1 and _long_contiguous(specs[c][0])]
    if loose:
        kernel = _fused_kernel()
        one = np.zeros((1, 4), np.int64)
        kk, pp, ss = np.empty(1, np.int64), np.empty(1), np.empty(1)
        bad = np.zeros(1, np.bool_)
        H = np.empty((1, 1))
        rest = [c for c in rest if c not in loose]
        for c in loose:
            y = specs[c][0]
            kernel(y.reshape(1, -1), one, 0, 1, kk, pp, ss, bad, H, False)
            if bad[0]:
                rest.append(c)
            else:
                k[c], peak[c], sumsq[c] = kk[0], pp[0], ss[0]
    for c in rest:
        spec = specs[c]
        if len(spec) == 1:
            y = spec[0]
        else:
            y = made[c] if c in made else np.hypot(spec[0], spec[1])
            made[c] = y
        y = np.asarray(y, dtype=np.float64)
        k[c], sumsq[c] = _peak_and_sumsq(y)
        peak[c] = abs(float(y[k[c]]))
    for c, first in same.items():       # the same column: the same numbers
        k[c], peak[c], sumsq[c] = k[first], peak[first], sumsq[first]
    return k, peak, sumsq, made


def _long_contiguous(y) -> bool:
    return (HAVE_NUMBA and isinstance(y, np.ndarray) and y.ndim == 1
            and y.dtype == np.float64 and y.flags.c_contiguous
            and y.shape[0] >= FUSED_MIN_SAMPLES)


def _balanced(cost: np.ndarray, n: int) -> list[slice]:
    """``n`` contiguous slices of ``cost`` (sorted, largest first) of about equal sums."""
    if n <= 1 or len(cost) < 2:
        return [slice(0, len(cost))]
    edges = np.searchsorted(np.cumsum(cost), np.sum(cost) * np.arange(1, n) / n)
    edges = [0] + sorted(set(int(e) + 1 for e in edges if 0 <= e < len(cost) - 1)) + [len(cost)]
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]
