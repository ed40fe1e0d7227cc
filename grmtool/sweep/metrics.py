"""Metrics: what a sweep records of each variant's :class:`~grmtool.analysis.results.Results`.

A :class:`Metric` has a name and gives one or more columns ``<name>.<item>`` (``item``
is an actuator, gear pair or joint of the mechanism). ``columns(mech)`` lists them
before anything runs (so a constraint or objective naming a column that does not exist
fails at once); ``compute(results)`` gives their values over one trajectory; over
several trajectories a column keeps its worst value (``worst="max"`` for loads,
``"min"`` for e.g. safety factors).

Metrics are pluggable: :func:`register_metric` adds one under its name, and a sweep
file may also name ``package.module:attribute`` (a :class:`Metric` importable on every
worker). The sizing report's pass/fail and safety factors are meant to arrive this way:
a ``sizing`` metric whose ``columns`` are e.g. ``sizing.g41.safety_bending`` with
``worst="min"`` and a 0/1 ``sizing.pass``.
"""
from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..model.mechanism import Mechanism
from ..analysis.results import Results


@dataclass(frozen=True)
class Metric:
    """A named family of scalar columns computed from one analysis."""

    name: str
    columns: Callable[[Mechanism], list[str]]
    compute: Callable[[Results], dict[str, float]]
    worst: Literal["max", "min"] = "max"
    unit: str = ""
    doc: str = ""
    #: NaN means "not applicable / not rated" (an empty cell, never an error of the
    #: variant); other metrics' non-finite values make the variant an ``error``.
    nullable: bool = False
    #: over a duty-cycle file's mixture of motions (docs/sweep.md): ``"worst"`` the worst
    #: of the motions' values (peaks), ``"rms"`` √(Σ share · value²) (RMS over the
    #: operating time), ``"joined"`` computed on the equivalent cycle of
    #: :func:`grmtool.trajectory.mixture.mixture_results` (Miner's rule: sizing)
    mixture: Literal["worst", "rms", "joined"] = "joined"


METRICS: dict[str, Metric] = {}


def register_metric(metric: Metric) -> Metric:
    """Make ``metric`` available to sweep files under ``metric.name``."""
    METRICS[metric.name] = metric
    return metric


def resolve_metric(name: str) -> Metric:
    """A registered metric, or ``module:attribute`` imported; raises ``KeyError`` with
    the reason."""
    if name in METRICS:
        return METRICS[name]
    if ":" in name:
        module, _, attr = name.partition(":")
        try:
            obj = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise KeyError(f"cannot import the metric {name!r} ({exc})") from None
        if not isinstance(obj, Metric):
            raise KeyError(f"{name!r} is not a grmtool.sweep.Metric")
        return obj
    raise KeyError(f"unknown metric {name!r}; the metrics are: {', '.join(METRICS)}"
                   " (or package.module:attribute)")


def _peak(a: np.ndarray) -> np.ndarray:
    return np.abs(a).max(axis=0) if a.shape[0] else np.zeros(a.shape[1:])


def _rms(a: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(a * a, axis=0)) if a.shape[0] else np.zeros(a.shape[1:])


def _per(name: str, names, values: np.ndarray) -> dict[str, float]:
    return {f"{name}.{n}": float(v) for n, v in zip(names, values)}


def _actuator_metric(name: str, attr: str, reduce, unit: str, doc: str,
                     mixture: str = "worst") -> Metric:
    return Metric(
        name,
        columns=lambda m: [f"{name}.{a}" for a in m.actuator_names],
        compute=lambda r: _per(name, getattr(r, attr).names, reduce(getattr(r, attr).array)),
        unit=unit, doc=doc, mixture=mixture)


def _bearing_metric(name: str, field: str, unit: str, doc: str) -> Metric:
    def compute(r: Results) -> dict[str, float]:
        f, mo = r.joint_force, r.joint_moment
        series = {"radial": np.hypot(f[..., 0], f[..., 1]), "axial": f[..., 2],
                  "tilt": np.hypot(mo[..., 0], mo[..., 1])}[field]
        return _per(name, r.mechanism.joint_names, _peak(series))
    return Metric(name, columns=lambda m: [f"{name}.{j}" for j in m.joint_names],
                  compute=compute, unit=unit, doc=doc, mixture="worst")


for _m in (
    _actuator_metric("peak_torque", "motor_torque", _peak, "N m", "peak |motor torque|"),
    _actuator_metric("rms_torque", "motor_torque", _rms, "N m", "RMS motor torque",
                     mixture="rms"),
    _actuator_metric("peak_speed", "motor_speed", _peak, "rad/s", "peak |motor speed|"),
    Metric("peak_tangential",
           columns=lambda m: [f"peak_tangential.{g}" for g in m.gears.names],
           compute=lambda r: _per("peak_tangential", r.tangential.names,
                                  _peak(r.tangential.array)),
           unit="N", doc="peak |tangential mesh force| per gear pair", mixture="worst"),
    _bearing_metric("peak_radial", "radial", "N", "peak radial bearing force per joint"),
    _bearing_metric("peak_axial", "axial", "N", "peak |axial bearing force| per joint"),
    _bearing_metric("peak_tilt", "tilt", "N m", "peak tilting moment per joint"),
):
    register_metric(_m)

#: The metrics of a sweep file without ``metrics:``.
DEFAULT_METRICS = tuple(METRICS)

SIZING_MARGINS = ("lewis", "bending", "contact")


def _sizing_columns(m: Mechanism) -> list[str]:
    return ["sizing.pass", "sizing.checked"] + [f"sizing.{g}.{k}" for g in m.gears.names
                                                for k in SIZING_MARGINS]


def _sizing_compute(r: Results) -> dict[str, float]:
    """The sizing report of this variant (grmtool.sizing): ``sizing.pass`` 1 when its
    status is ``pass`` (every gear, bearing and motor checked and passing), else 0;
    ``sizing.checked`` 1 when no part lacks the data to be checked; per gear
    pair its safety margins (Lewis, AGMA bending and contact; NaN where not rated)."""
    from ..sizing.report import build_report
    data = build_report(r).data
    out = {"sizing.pass": 1.0 if data["status"] == "pass" else 0.0,
           "sizing.checked": 0.0 if data["incomplete"] else 1.0}
    for g in r.mechanism.gears.names:
        margins = data["gears"].get(g, {}).get("margins") or {}
        for k in SIZING_MARGINS:
            v = margins.get(k)
            out[f"sizing.{g}.{k}"] = float(v) if isinstance(v, (int, float)) else float("nan")
    return out


register_metric(Metric("sizing", columns=_sizing_columns, compute=_sizing_compute,
                       worst="min", nullable=True,
                       doc="the sizing report: sizing.pass (1/0), sizing.checked (1/0) and"
                       " each gear pair's safety margins (lewis, bending, contact; empty"
                       " where not rated)"))


def mixture_values(metric: Metric, per_motion: list[dict[str, float]], shares,
                   joined: Callable[[], Results]) -> dict[str, float]:
    """The value of ``metric`` over a mixture from its values per motion (in the order of
    ``shares``, the motions' shares of the operating time), by ``metric.mixture``;
    ``joined()`` gives the mixture's equivalent cycle (called only when needed)."""
    if metric.mixture == "joined":
        return {k: float(v) for k, v in metric.compute(joined()).items()}
    out: dict[str, float] = {}
    for col in per_motion[0]:
        vals = [float(p[col]) for p in per_motion]
        if any(v != v for v in vals):
            out[col] = float("nan")
        elif metric.mixture == "rms":
            out[col] = math.sqrt(math.fsum(s * v * v for s, v in zip(shares, vals)))
        else:
            out[col] = max(vals) if metric.worst == "max" else min(vals)
    return out


def accumulate(acc: dict[str, float], metric: Metric, values: dict[str, float]) -> None:
    """Fold one trajectory's ``values`` of ``metric`` into ``acc``, keeping the worst."""
    pick = max if metric.worst == "max" else min
    for col, v in values.items():
        v = float(v)
        if col not in acc:
            acc[col] = v
        elif v != v or acc[col] != acc[col]:     # not rated over one trajectory: not rated
            acc[col] = float("nan")
        else:
            acc[col] = pick(acc[col], v)
