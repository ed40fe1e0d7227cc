"""Load spectra, streamed over chunks of results: the load duration distribution (LDD) of
every gear pair and bearing (:mod:`grmtool.output.ldd`, which explains the bins) and
rainflow-counted load ranges of every mesh (:mod:`grmtool.output.rainflow`), collected by
:class:`SpectraCollector` and written as spectrum_gears.csv, spectrum_bearings.csv and
rainflow.csv. Each mesh's counted rainflow ranges go into bins of the LDD's kind (64
bins from 0, a 1-2-5 width), with their cycle count (half cycles 0.5), mean range and mean.
"""
from __future__ import annotations

import math

import numpy as np

from .ldd import _Ldd, nice_width, unit_combination
from .rainflow import Rainflow, rainflow_cycles, turning_points

RANGE_BINS = 64
#: exponents of the sums kept per bin: gear bending and contact (sizing defaults) and
#: the bearing life exponents (ball 3, roller 10/3)
GEAR_EXPONENTS = {"bending": 8.7, "contact": 6.6}
BEARING_EXPONENTS = {"ball": 3.0, "roller": 10.0 / 3.0}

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


__all__ = ["SpectraCollector", "SPECTRUM_FILES", "GEAR_EXPONENTS", "BEARING_EXPONENTS", "Rainflow",
           "rainflow_cycles", "turning_points", "nice_width", "unit_combination"]
