"""Load duration distributions (LDD), streamed over chunks of results: the bin sums of
one part (:class:`_Ldd`) on axes whose width doubles as needed; the load spectra
(:mod:`grmtool.output.spectra`) keep one per gear pair and bearing.

Load duration distribution
--------------------------
For each gear pair: bins of the tangential force |F_t| (N) per loaded flank (the sign of
F_t, see :func:`grmtool.sizing.loads.flanks`) × bins of the speed |ω_j| of gear j
relative to its carrier (rpm); for each joint's bearing: bins of the radial force (N) ×
bins of the joint's speed (rpm), one flank. Each bin holds

- ``time`` (s): each sample carries half of the time step on either side (the
  trapezoidal rule, Σ = duration);
- ``revolutions``: each sample carries half of the rotation |Δq|/2π on either side
  (exactly the weights w_i of :func:`grmtool.sizing.loads.sample_revolutions`, so the
  report's cycle counts and equivalent loads are sums over these bins);
- the revolution-weighted sums Σ w|F|^p for the report's exponents (bending and
  contact; 3 and 10/3 for bearings) from which the equivalent loads follow *exactly*,
  and the time-weighted mean load, mean speed (and for bearings mean axial force and
  tilt moment) of the bin's samples.

Bins are ``[k h, (k+1) h)`` from 0, 32 load bins and 16 speed bins; the width h starts at
a 1-2-5 step above the first chunk's largest value / count and doubles (pairs of bins
merged, exactly) whenever a later value falls beyond the last bin. Samples exactly at 0
fall in the first bin; a sample with F_t = 0 belongs to neither flank (it is counted in
the ``positive`` flank's first bin with zero load, the way the report counts it unloaded).
"""
from __future__ import annotations

import math

import numpy as np

from ..sizing.loads import TWO_PI

LOAD_BINS = 32
SPEED_BINS = 16
RPM = 60.0 / TWO_PI


def nice_width(top: float, bins: int) -> float:
    """Smallest 1-2-5 × 10^k step with ``bins`` steps covering ``top`` (> 0)."""
    if not top > 0 or not math.isfinite(top):
        return 1.0
    raw = top / bins
    e = math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        h = m * 10.0 ** e
        if h * bins > top:
            return h
    return 20.0 * 10.0 ** e


class _Axis:
    """A bin axis [k h, (k+1) h), k < count, doubling h as needed."""

    def __init__(self, count: int):
        self.count = count
        self.h: float | None = None

    def doublings(self, top: float) -> int:
        """How often h must double so that ``top`` falls in the last bin or below."""
        if self.h is None:
            self.h = nice_width(top, self.count)
            return 0
        k = 0
        while top >= self.h * (2 ** k) * self.count:
            k += 1
        return k

    def index(self, x: np.ndarray) -> np.ndarray:
        """min(int(x / h), count - 1); NaN in the last bin too (as the compiled pass),
        never converted to an index."""
        q = x / self.h
        return np.where(q < self.count, q, self.count - 1).astype(np.int64)


def _merge(a: np.ndarray, axis: int, times: int) -> np.ndarray:
    """Merge neighbouring bin pairs along ``axis`` ``times`` times (h doubles each)."""
    for _ in range(times):
        a = np.moveaxis(a, axis, 0)
        half = a.shape[0] // 2
        merged = a[0::2] + a[1::2]
        a = np.concatenate([merged, np.zeros((a.shape[0] - half,) + a.shape[1:])], axis=0)
        a = np.moveaxis(a, 0, axis)
    return a


class _Ldd:
    """One part's load duration distribution: (flanks, load bins, speed bins) sums."""

    FIELDS = ("time", "revolutions", "load_time", "speed_time", "x1_time", "x2_time")

    def __init__(self, exponents: dict[str, float], flanks: int):
        # flanks == 3 for gears: positive, negative, unloaded (F_t == 0)
        self.exponents = exponents
        self.flanks = flanks
        self.load = _Axis(LOAD_BINS)
        self.speed = _Axis(SPEED_BINS)
        self.data: dict[str, np.ndarray] | None = None
        self._prev: dict | None = None         # last sample of the previous chunk

    def _names(self):
        return list(self.FIELDS) + [f"sum_p_{k}" for k in self.exponents]

    def _grow(self, top_load: float, top_speed: float) -> None:
        dl = self.load.doublings(top_load)
        ds = self.speed.doublings(top_speed)
        if self.data is None:
            shape = (self.flanks, LOAD_BINS, SPEED_BINS)
            self.data = {k: np.zeros(shape) for k in self._names()}
            return
        if dl or ds:
            for k, a in self.data.items():
                self.data[k] = _merge(_merge(a, 1, dl), 2, ds)
            self.load.h *= 2 ** dl
            self.speed.h *= 2 ** ds
            if self._prev is not None:
                self._prev["il"] >>= dl
                self._prev["is"] >>= ds

    def add(self, t: np.ndarray, load: np.ndarray, speed: np.ndarray, angle: np.ndarray,
            x1: np.ndarray | None = None, x2: np.ndarray | None = None) -> None:
        """One chunk: signed load (flanks=2) or load >= 0 (flanks=1), speed rad/s, angle rad."""
        n = t.size
        if n == 0:
            return
        mag = np.abs(load)
        spd = np.abs(speed) * RPM
        self._grow(float(mag.max()), float(spd.max()))
        il, is_ = self.load.index(mag), self.speed.index(spd)
        if self.flanks == 3:
            fl = np.where(load > 0, 0, np.where(load < 0, 1, 2)).astype(np.int64)
        else:
            fl = np.zeros(n, np.int64)
        # half of each interval to either end; the interval from the previous chunk's last
        # sample: its half to that sample's bin, the other half to this chunk's first
        dt = np.diff(t)
        dq = np.abs(np.diff(angle)) / TWO_PI
        wt = np.zeros(n)
        wq = np.zeros(n)
        wt[:-1] += 0.5 * dt
        wt[1:] += 0.5 * dt
        wq[:-1] += 0.5 * dq
        wq[1:] += 0.5 * dq
        p = self._prev
        if p is not None:
            dt0 = 0.5 * (t[0] - p["t"])
            dq0 = 0.5 * abs(angle[0] - p["q"]) / TWO_PI
            wt[0] += dt0
            wq[0] += dq0
            self._deposit(np.array([p["fl"]]), np.array([p["il"]]), np.array([p["is"]]),
                          np.array([dt0]), np.array([dq0]), np.array([p["mag"]]),
                          np.array([p["spd"]]), np.array([p["x1"]]), np.array([p["x2"]]))
        z = np.zeros(n)
        self._deposit(fl, il, is_, wt, wq, mag, spd, z if x1 is None else np.abs(x1),
                      z if x2 is None else np.abs(x2))
        self._prev = {"t": float(t[-1]), "q": float(angle[-1]), "fl": int(fl[-1]),
                      "il": int(il[-1]), "is": int(is_[-1]), "mag": float(mag[-1]),
                      "spd": float(spd[-1]),
                      "x1": 0.0 if x1 is None else float(abs(x1[-1])),
                      "x2": 0.0 if x2 is None else float(abs(x2[-1]))}

    def add_columns(self, t: np.ndarray, load: np.ndarray, QD: np.ndarray, Q: np.ndarray,
                    combo: tuple, x1: np.ndarray | None = None,
                    x2: np.ndarray | None = None) -> None:
        """As :meth:`add`, in one compiled pass over the chunk (numba): the speed and the
        angle are ``c1 X[:, j1] + c2 X[:, j2]`` of the columns of ``QD`` (rad/s) and ``Q``
        (rad), ``combo = (j1, c1, j2, c2)`` with coefficients ±1 (``j2 = -1``: one
        column), which is a matrix-vector product's value to the bit (the products are
        exact; a sum of two terms does not depend on the order). Every bin sum is the
        numpy path's, bit for bit (tests/unit/test_spectra.py)."""
        from .streamkernels import _ldd_chunk, _ldd_top
        n = t.size
        if n == 0:
            return
        j1, c1, j2, c2 = int(combo[0]), float(combo[1]), int(combo[2]), float(combo[3])

        def column(X):
            return X[:, j1] * c1 if j2 < 0 else X[:, j1] * c1 + X[:, j2] * c2
        if self.data is None:
            # the first chunk: its largest values set the bins before the pass
            top_l, top_s = _ldd_top(load, QD, j1, c1, j2, c2)
            if not (math.isfinite(top_l) and math.isfinite(top_s)):
                self.add(t, load, column(QD), column(Q), x1, x2)
                return
            self._grow(float(top_l), float(top_s))
        p = self._prev
        dt0 = dq0 = 0.0
        if p is not None:
            a0 = float(Q[0, j1]) * c1 if j2 < 0 else float(Q[0, j1]) * c1 + float(Q[0, j2]) * c2
            dt0 = 0.5 * (t[0] - p["t"])
            dq0 = 0.5 * abs(a0 - p["q"]) / TWO_PI
        names = self._names()
        exps = np.array(list(self.exponents.values()), dtype=np.float64)
        last = np.empty(8)
        top = np.empty(2)
        has_x = x1 is not None

        def run():
            # the chunk's bin sums on the bins as they are (the pass also finds the
            # chunk's largest values: whether the bins held them)
            out = np.zeros((len(names), self.flanks * LOAD_BINS * SPEED_BINS))
            _ldd_chunk(t, load, QD, Q, j1, c1, j2, c2, x1 if has_x else t,
                       x2 if has_x else t, has_x, self.flanks, float(self.load.h),
                       float(self.speed.h), LOAD_BINS, SPEED_BINS, exps, _power_limit(exps),
                       p is not None, float(dt0), float(dq0), out, last, top)
            return out
        out = run()
        top_l, top_s = float(top[0]), float(top[1])
        if not (math.isfinite(top_l) and math.isfinite(top_s)
                and np.isfinite(out[2:4]).all()):
            # NaN or infinite values (a NaN is never the largest value, but its bin's
            # load*time or speed*time sum is NaN; or sums that overflow): the numpy
            # path, whatever it does with them
            self.add(t, load, column(QD), column(Q), x1, x2)
            return
        if (top_l >= self.load.h * self.load.count
                or top_s >= self.speed.h * self.speed.count):
            # a value beyond the last bin: the bins widen (as _grow from the chunk's
            # largest values before the pass) and the pass runs again on them
            self._grow(top_l, top_s)
            out = run()
        if p is not None:
            self._deposit(np.array([p["fl"]]), np.array([p["il"]]), np.array([p["is"]]),
                          np.array([dt0]), np.array([dq0]), np.array([p["mag"]]),
                          np.array([p["spd"]]), np.array([p["x1"]]), np.array([p["x2"]]))
        for row, key in enumerate(names):
            self.data[key] += out[row].reshape(self.data[key].shape)
        self._prev = {"t": float(t[-1]), "q": float(last[7]), "fl": int(last[0]),
                      "il": int(last[1]), "is": int(last[2]), "mag": float(last[3]),
                      "spd": float(last[4]), "x1": float(last[5]), "x2": float(last[6])}

    def _deposit(self, fl, il, is_, wt, wq, mag, spd, x1, x2) -> None:
        from .streamstats import deposit
        flat = ((fl * LOAD_BINS + il) * SPEED_BINS + is_).astype(np.int64)
        names = self._names()
        size = self.flanks * LOAD_BINS * SPEED_BINS
        out = np.zeros((len(names), size))
        f64 = (lambda a: np.ascontiguousarray(a, dtype=np.float64))
        deposit(flat, f64(wt), f64(wq), f64(mag), f64(spd), f64(x1), f64(x2),
                list(self.exponents.values()), out)
        for row, key in enumerate(names):
            self.data[key] += out[row].reshape(self.data[key].shape)

    # ------------------------------------------------------------------ results
    def equivalent(self, exponent_key: str, flank: int | None = None) -> float:
        """(Σ w |F|^p / Σ w)^(1/p) over the bins (one flank, or all): exactly the report's
        :func:`grmtool.sizing.loads.equivalent_load` of the same samples."""
        if self.data is None:
            return float("nan")
        sl = slice(None) if flank is None else slice(flank, flank + 1)
        w = float(self.data["revolutions"][sl].sum())
        if w <= 0:
            return float("nan")
        p = self.exponents[exponent_key]
        return (float(self.data[f"sum_p_{exponent_key}"][sl].sum()) / w) ** (1.0 / p)

    def rows(self, flank_names: list[str]) -> list[list]:
        d = self.data
        if d is None:
            return []
        out = []
        f_idx, l_idx, s_idx = np.nonzero(d["time"] + d["revolutions"] > 0)
        total = float(d["time"].sum())
        for f, k, j in zip(f_idx, l_idx, s_idx):
            tm = float(d["time"][f, k, j])
            mean = (lambda key: float(d[key][f, k, j]) / tm if tm > 0 else float("nan"))
            out.append([flank_names[f], k * self.load.h, (k + 1) * self.load.h,
                        j * self.speed.h, (j + 1) * self.speed.h, tm,
                        tm / total if total > 0 else float("nan"),
                        float(d["revolutions"][f, k, j]), mean("load_time"), mean("speed_time"),
                        mean("x1_time"), mean("x2_time")])
        return out


def _power_limit(exps: np.ndarray) -> float:
    """A load up to which ``load ** p`` is finite (<= 1e300) for every exponent (all > 0),
    else -1: a sample without rotation below it adds exactly +0 to the power sums."""
    if exps.size == 0 or not np.all(exps > 0):
        return -1.0
    return 10.0 ** (300.0 / float(exps.max()))


def unit_combination(row: np.ndarray) -> tuple | None:
    """``(j1, c1, j2, c2)`` when ``X @ row`` is ``c1 X[:, j1] + c2 X[:, j2]`` with
    coefficients ±1 (one or two nonzero entries; ``j2 = -1`` for one), else None."""
    nz = np.flatnonzero(row)
    if not 1 <= nz.size <= 2 or not np.all(np.abs(row[nz]) == 1.0):
        return None
    j2, c2 = (int(nz[1]), float(row[nz[1]])) if nz.size == 2 else (-1, 0.0)
    return int(nz[0]), float(row[nz[0]]), j2, c2
