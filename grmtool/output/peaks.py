"""The summary's running peaks, their times and the RMS of named columns (:class:`Peaks`),
chunk by chunk; :func:`peak_specs`: a summary table's columns as the specs of the
compiled pass (:func:`grmtool.output.streamstats.peaks_of`), no column built."""
from __future__ import annotations

import numpy as np

from ..analysis.results import Results
from .tableoptions import TABLES
from .tables import BEARING_FIELDS


class Peaks:
    """Running peak |value|, its time, and RMS of named columns."""

    def __init__(self):
        self.peak: dict[str, float] = {}
        self.at: dict[str, float] = {}
        self.sumsq: dict[str, float] = {}
        self.count = 0

    def add(self, t: np.ndarray, names: list[str], block) -> None:
        """``block`` (columns, samples), contiguous rows, or a list of 1-D columns."""
        if len(t) == 0:
            return
        from .streamstats import block_peaks, column_peaks
        if isinstance(block, list):
            k, sumsq = column_peaks(block)
            peaks = np.array([abs(float(y[i])) for y, i in zip(block, k)])
        else:
            k, sumsq = block_peaks(block)
            peaks = np.abs(block[np.arange(len(names)), k])
        for c, name in enumerate(names):
            v = float(peaks[c])
            if v > self.peak.get(name, -1.0):
                self.peak[name], self.at[name] = v, float(t[k[c]])
            self.sumsq[name] = self.sumsq.get(name, 0.0) + float(sumsq[c])
        self.count += len(t)

    def add_specs(self, t: np.ndarray, names: list[str], specs: list,
                  hypot_out: np.ndarray | None = None) -> dict:
        """As :meth:`add` for :func:`grmtool.output.streamstats.peaks_of` specs (a column, or
        the √(x² + y²) of two); returns the √ columns ({spec index: array})."""
        if len(t) == 0:
            return {}
        from .streamstats import peaks_of
        k, peaks, sumsq, made = peaks_of(specs, hypot_out=hypot_out)
        for c, name in enumerate(names):
            v = float(peaks[c])
            if v > self.peak.get(name, -1.0):
                self.peak[name], self.at[name] = v, float(t[k[c]])
            self.sumsq[name] = self.sumsq.get(name, 0.0) + float(sumsq[c])
        self.count += len(t)
        return made

    def result(self) -> dict:
        return {n: {"peak": self.peak[n], "at": self.at[n],
                    "rms": float(np.sqrt(self.sumsq[n] / self.count))} for n in self.peak}


def peak_specs(table: str, r: Results) -> tuple[list[str], list]:
    """The columns of a summary table as :func:`grmtool.output.streamstats.peaks_of` specs, in
    the order of its table builder; a bearing's radial force and tilt are the hypot of
    two columns (not built here), its axial force |fz| has the peak and Σ² of fz."""
    if table != "bearings":
        cols = TABLES[table](r)
        return list(cols), [(y,) for y in cols.values()]
    names, specs = [], []
    f, mo = r.joint_force, r.joint_moment
    for j, joint in enumerate(r.mechanism.joint_names):
        fx, fy, fz, mx, my = f[:, j, 0], f[:, j, 1], f[:, j, 2], mo[:, j, 0], mo[:, j, 1]
        per = {"fx": (fx,), "fy": (fy,), "fz": (fz,), "mx": (mx,), "my": (my,),
               "radial": (fx, fy), "axial": (fz,), "tilt": (mx, my)}
        for key in BEARING_FIELDS:
            names.append(f"{joint}.{key}")
            specs.append(per[key])
    if r.friction is not None:          # friction columns, as bearing_columns adds them
        for j, joint in enumerate(r.mechanism.joint_names):
            names += [f"{joint}.friction_torque", f"{joint}.friction_loss"]
            specs += [(r.friction.bearing_torque[:, j],), (r.friction.bearing_loss[:, j],)]
    return names, specs
