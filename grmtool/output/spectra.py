"""Load spectra, streamed over chunks of results: the load duration distribution (LDD) of
every gear pair and bearing, and rainflow-counted load ranges of every mesh.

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

Rainflow
--------
ASTM E1049-85 section 5.4.4 (three-point rainflow with the starting-point rule), on the
signed tangential force of each mesh, over the whole run: the turning points are found
vectorised per chunk (plateaus dropped; the run's first and last samples are turning
points), the stack carries over from chunk to chunk, the residue is counted as half
cycles at the end. Counted ranges go into bins of the same kind as above (64 bins), with
their cycle count (half cycles 0.5) and the sum of range^p for each exponent.
"""
from __future__ import annotations

import math

import numpy as np

from ..sizing.loads import TWO_PI

LOAD_BINS = 32
SPEED_BINS = 16
RANGE_BINS = 64
RPM = 60.0 / TWO_PI
#: exponents of the sums kept per bin: gear bending and contact (sizing defaults) and
#: the bearing life exponents (ball 3, roller 10/3)
GEAR_EXPONENTS = {"bending": 8.7, "contact": 6.6}
BEARING_EXPONENTS = {"ball": 3.0, "roller": 10.0 / 3.0}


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
        return np.minimum((x / self.h).astype(np.int64), self.count - 1)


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
        top_l, top_s = _ldd_top(load, QD, j1, c1, j2, c2)
        if not (math.isfinite(top_l) and math.isfinite(top_s)):
            # NaN or infinite values: the numpy path, whatever it does with them
            def column(X):
                return X[:, j1] * c1 if j2 < 0 else X[:, j1] * c1 + X[:, j2] * c2
            self.add(t, load, column(QD), column(Q), x1, x2)
            return
        self._grow(float(top_l), float(top_s))
        p = self._prev
        dt0 = dq0 = 0.0
        if p is not None:
            a0 = float(Q[0, j1]) * c1 if j2 < 0 else float(Q[0, j1]) * c1 + float(Q[0, j2]) * c2
            dt0 = 0.5 * (t[0] - p["t"])
            dq0 = 0.5 * abs(a0 - p["q"]) / TWO_PI
            self._deposit(np.array([p["fl"]]), np.array([p["il"]]), np.array([p["is"]]),
                          np.array([dt0]), np.array([dq0]), np.array([p["mag"]]),
                          np.array([p["spd"]]), np.array([p["x1"]]), np.array([p["x2"]]))
        names = self._names()
        exps = np.array(list(self.exponents.values()), dtype=np.float64)
        out = np.zeros((len(names), self.flanks * LOAD_BINS * SPEED_BINS))
        last = np.empty(8)
        has_x = x1 is not None
        _ldd_chunk(t, load, QD, Q, j1, c1, j2, c2, x1 if has_x else t, x2 if has_x else t,
                   has_x, self.flanks, float(self.load.h), float(self.speed.h), LOAD_BINS,
                   SPEED_BINS, exps, _power_limit(exps), p is not None, float(dt0),
                   float(dq0), out, last)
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


# ------------------------------------------------------------------------ rainflow

def turning_points(x: np.ndarray) -> np.ndarray:
    """Indices of the turning points of ``x``: the first and the last distinct value and
    every change of direction (a plateau counts once, by its first sample)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return np.zeros(0, np.int64)
    idx = np.nonzero(np.concatenate([[True], np.diff(x) != 0]))[0]
    if idx.size <= 2:
        return idx
    d = np.diff(x[idx]) > 0
    turn = np.nonzero(d[1:] != d[:-1])[0] + 1
    return np.concatenate([[idx[0]], idx[turn], [idx[-1]]])


class Rainflow:
    """ASTM E1049-85 5.4.4 rainflow counting, streamed: :meth:`add` chunks of a signal,
    then :meth:`finish` counts the residue; :attr:`cycles` lists (range, mean, count)."""

    def __init__(self):
        self.stack: list[float] = []
        self.last: float | None = None       # the last confirmed turning point
        self.pending: float | None = None    # the running extreme after it
        self.cycles: list[tuple[float, float, float]] = []
        self.done = False

    def _push(self, value: float) -> None:
        st = self.stack
        st.append(value)
        while len(st) >= 3:
            x = abs(st[-1] - st[-2])
            y = abs(st[-2] - st[-3])
            if x < y:
                break
            if len(st) == 3:                 # Y contains the starting point
                self.cycles.append((y, 0.5 * (st[0] + st[1]), 0.5))
                st.pop(0)
            else:
                self.cycles.append((y, 0.5 * (st[-2] + st[-3]), 1.0))
                last = st.pop()
                st.pop()
                st.pop()
                st.append(last)

    def add(self, x: np.ndarray) -> None:
        """The next samples of the signal."""
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return
        head = [v for v in (self.last, self.pending) if v is not None]
        y = np.concatenate([np.array(head, dtype=float), x])
        tp = y[turning_points(y)]
        # tp[0] is self.last (already pushed) but on the first chunk; the final turning
        # point is provisional: the next chunk may extend it
        if self.last is None:
            self._push(float(tp[0]))
        for v in tp[1:-1]:
            self._push(float(v))
        if tp.size >= 2:
            self.last, self.pending = float(tp[-2]), float(tp[-1])
        else:
            self.last, self.pending = float(tp[0]), None

    def finish(self) -> list[tuple[float, float, float]]:
        """Count the residue as half cycles; returns :attr:`cycles`."""
        if self.done:
            return self.cycles
        if self.pending is not None:
            self._push(self.pending)
        st = self.stack
        for a, b in zip(st[:-1], st[1:]):
            self.cycles.append((abs(b - a), 0.5 * (a + b), 0.5))
        self.done = True
        return self.cycles


def rainflow_cycles(x: np.ndarray) -> list[tuple[float, float, float]]:
    """(range, mean, count) of every cycle and half cycle of ``x`` (ASTM E1049-85)."""
    rf = Rainflow()
    rf.add(x)
    return rf.finish()


# ------------------------------------------------------------------------ collector
GEAR_FLANKS = ["positive", "negative", "unloaded"]
SPECTRUM_FILES = ("spectrum_gears.csv", "spectrum_bearings.csv", "rainflow.csv")
LDD_HEADER = ["part", "flank", "load_low", "load_high", "speed_low_rpm", "speed_high_rpm",
              "time_s", "time_share", "revolutions", "load_mean", "speed_mean_rpm"]


class SpectraCollector:
    """The load spectra of an analysis, chunk by chunk (:meth:`add`), written by
    :meth:`write` into the analysis folder (:data:`SPECTRUM_FILES`). A chunk of
    ``COMPILED_MIN_SAMPLES`` or more takes one compiled pass per part
    (:meth:`_Ldd.add_columns`; ``fused = False``: :meth:`_Ldd.add` on numpy's products,
    the same numbers, for tests and benchmarks)."""

    fused = True

    def __init__(self, mech, gear_exponents: dict[str, float] | None = None):
        self.mech = mech
        self.gear_exponents = dict(gear_exponents or GEAR_EXPONENTS)
        gs = mech.gears
        self.gears = {name: _Ldd(self.gear_exponents, 3) for name in gs.names}
        self.rain = {name: Rainflow() for name in gs.names}
        self.bearings = {name: _Ldd(BEARING_EXPONENTS, 1) for name in mech.joint_names}

    def add(self, r, bearing: dict | None = None) -> None:
        """One chunk of Results; ``bearing``: its bearing columns if already computed
        (``<joint>.radial``, ``.axial``, ``.tilt``, as :func:`grmtool.output.tables.bearing_columns`)."""
        if r.joint_angle is None or r.samples == 0:
            return
        gs = self.mech.gears
        q = r.joint_angle
        qd = r.joint_rate if r.joint_rate is not None else np.gradient(q, r.t, axis=0)
        from .streamstats import COMPILED_MIN_SAMPLES, HAVE_NUMBA
        if self.fused and HAVE_NUMBA and r.samples >= COMPILED_MIN_SAMPLES:
            self._add_compiled(r, q, qd, bearing)
            return
        for u, name in enumerate(gs.names):
            f = r.tangential[name]
            self.gears[name].add(r.t, f, qd @ gs.rotation_j[u], q @ gs.rotation_j[u])
            self.rain[name].add(f)
        if bearing is None:
            from .tables import bearing_columns
            bearing = bearing_columns(r)
        for j, name in enumerate(self.mech.joint_names):
            self.bearings[name].add(r.t, bearing[f"{name}.radial"], qd[:, j], q[:, j],
                                    bearing[f"{name}.axial"], bearing[f"{name}.tilt"])

    def _add_compiled(self, r, q, qd, bearing) -> None:
        """:meth:`add` of a long chunk: one compiled pass per part (the same numbers)."""
        gs = self.mech.gears
        for u, name in enumerate(gs.names):
            f = r.tangential[name]
            combo = unit_combination(gs.rotation_j[u])
            if combo is None:           # general coefficients: numpy's products and sums
                self.gears[name].add_columns(r.t, f, (qd @ gs.rotation_j[u])[:, None],
                                             (q @ gs.rotation_j[u])[:, None], (0, 1.0, -1, 0.0))
            else:
                self.gears[name].add_columns(r.t, f, qd, q, combo)
            self.rain[name].add(f)
        if bearing is None:
            from .tables import bearing_columns
            bearing = bearing_columns(r)
        for j, name in enumerate(self.mech.joint_names):
            self.bearings[name].add_columns(r.t, bearing[f"{name}.radial"], qd, q, (j, 1.0, -1, 0.0),
                                            bearing[f"{name}.axial"], bearing[f"{name}.tilt"])

    def gear_equivalents(self) -> dict:
        """Equivalent tangential loads from the spectra, overall and per flank (N; None
        where the gear does not turn)."""
        out = {}
        for name, ldd in self.gears.items():
            e = {f"equivalent_{k}": _json(ldd.equivalent(k)) for k in self.gear_exponents}
            e["flanks"] = {GEAR_FLANKS[f]: {f"equivalent_{k}": _json(ldd.equivalent(k, f))
                                            for k in self.gear_exponents} for f in (0, 1)}
            out[name] = e
        return out

    def write(self, folder) -> dict:
        """spectrum_gears.csv, spectrum_bearings.csv, rainflow.csv; returns what the
        summary records about them."""
        import csv
        from pathlib import Path
        d = Path(folder)
        with open(d / SPECTRUM_FILES[0], "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(LDD_HEADER + ["torque_mean_j"])
            for u, (name, ldd) in enumerate(self.gears.items()):
                rj = float(self.mech.gears.radius_j[u])
                for row in ldd.rows(GEAR_FLANKS):
                    w.writerow([name] + [_g(v) for v in row[:10]] + [_g(row[8] * rj)])
        with open(d / SPECTRUM_FILES[1], "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(LDD_HEADER + ["axial_mean", "tilt_mean"])
            for name, ldd in self.bearings.items():
                for row in ldd.rows(["all"]):
                    w.writerow([name] + [_g(v) for v in row])
        rain_summary = {}
        with open(d / SPECTRUM_FILES[2], "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(["mesh", "range_low", "range_high", "cycles", "range_mean", "mean_mean"])
            for name, rf in self.rain.items():
                cyc = np.array(rf.finish(), dtype=float).reshape(-1, 3)
                top = float(cyc[:, 0].max()) if cyc.size else 0.0
                rain_summary[name] = {"cycles": float(cyc[:, 2].sum()), "max_range": top}
                if not cyc.size or top <= 0:
                    continue
                h = nice_width(top, RANGE_BINS)
                k = np.minimum((cyc[:, 0] / h).astype(np.int64), RANGE_BINS - 1)
                n = np.bincount(k, cyc[:, 2], RANGE_BINS)
                rs = np.bincount(k, cyc[:, 2] * cyc[:, 0], RANGE_BINS)
                ms = np.bincount(k, cyc[:, 2] * cyc[:, 1], RANGE_BINS)
                for b in np.nonzero(n)[0]:
                    w.writerow([name, _g(b * h), _g((b + 1) * h), _g(n[b]), _g(rs[b] / n[b]),
                                _g(ms[b] / n[b])])
        return {"files": list(SPECTRUM_FILES),
                "units": {"load": "N", "speed": "rpm", "time": "s"},
                "gears": self.gear_equivalents(), "rainflow": rain_summary,
                "exponents": self.gear_exponents}


def _json(x: float) -> float | None:
    """NaN (no rotation on that flank) as null in JSON."""
    return None if not math.isfinite(x) else x


def _g(v) -> str:
    return v if isinstance(v, str) else f"{float(v):.10g}"
