"""The sizing report: Results + the mechanism's compiled sizing keys -> one JSON-ready dict
(gears, bearings, motors, each with pass/fail and the size that would pass), plus the
tables as data (title, columns, rows of text) that the terminal and report.md render.

No printing here; :mod:`grmtool.cli.report_render` and :mod:`grmtool.sizing.write` render.
The verdict is in :mod:`.verdict`, the tables and detail rows in :mod:`.report_text` (both
also reachable from here).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.results import Results
from . import config, loads as ld
from .bearings import size_joint
from .gears import PairGeometry, size_pair
from .motors import inertia_ratio, size_motor
from .report_text import bearing_details, gear_details, motor_details, tables  # noqa: F401
from .verdict import EXIT_CODES, status_line, verdict  # noqa: F401
from .reducers import merge_verdict, size_reducers

VERSION = 1


@dataclass
class Report:
    """``data``: every number (report.json); ``histories``: arrays for the plots."""

    data: dict
    histories: dict = field(default_factory=dict)


def _idlers(mech) -> dict[int, set[int]]:
    """Gear pairs (index) whose gear j (0) / k (1) is an idler: one gear (same link, same
    teeth and pitch radius) meshing in two pairs."""
    gs = mech.gears
    seen: dict[tuple, list[tuple[int, int]]] = {}
    for u in range(gs.count):
        for side, link, teeth, r in ((0, gs.link_j[u], gs.teeth[u, 0], gs.radius_j[u]),
                                     (1, gs.link_k[u], gs.teeth[u, 1], gs.radius_k[u])):
            seen.setdefault((int(link), int(teeth), round(float(r), 9)), []).append((u, side))
    out: dict[int, set[int]] = {}
    for members in seen.values():
        if len(members) > 1:
            for u, side in members:
                out.setdefault(u, set()).add(side)
    return out


def motor_inertia(mech, joint_angle: np.ndarray) -> np.ndarray:
    """(N, n_act) kg m²: the diagonal of the mass matrix in actuator coordinates at each
    sample (joint_angle: (N, J), primary joints first), in chunks of 100 000 samples."""
    from ..dynamics.mass_matrix import mass_matrix
    theta = joint_angle[:, :mech.n_primary]
    out = np.empty((theta.shape[0], mech.n_actuators))
    for s in range(0, theta.shape[0], 100_000):
        out[s:s + 100_000] = np.diagonal(mass_matrix(mech, theta[s:s + 100_000], "actuators"),
                                         axis1=1, axis2=2)
    return out


def rotor_inertia(mech, a: int, aspec) -> tuple[float | None, str]:
    """(rotor inertia kg m², where it came from) of actuator a: the file's
    ``rotor_inertia``, else the axial inertia of the joint's child link when that is a
    secondary link (it spins about its own z, with its centre of mass on it)."""
    if aspec.rotor_inertia is not None:
        return float(aspec.rotor_inertia), "rotor_inertia"
    joint = int(mech.actuator_joint[a])
    child = joint + 1
    if joint >= mech.n_primary:
        return float(mech.inertia_in_link[child][2, 2]), f"axial inertia of {mech.link_names[child]}"
    return None, "none: give rotor_inertia (the motor drives a primary link directly)"


def build_report(results: Results, *, inputs: dict | None = None) -> Report:
    """Size every part of ``results.mechanism`` (its compiled sizing keys,
    ``Mechanism.sizing``) over the duty cycle of ``results``; errors name the mechanism
    file's key and line; ``inputs`` is echoed into the report."""
    mech = results.mechanism
    part = mech.sizing
    if part is None:
        raise ValueError("the mechanism carries no sizing part (build it with compile_mechanism)")
    config.check(part)
    config.check_gears(mech)
    if results.joint_angle is None:
        raise ValueError("the Results carry no joint angles (needed to count load cycles)")
    t = results.t
    q, qd = results.joint_angle, results.joint_rate
    sizing, src = config.defaults(part)
    histories: dict = {"t": t, "gears": {}, "bearings": {}, "motors": {}}
    warnings: list[str] = []
    duration = float(t[-1] - t[0]) if t.shape[0] > 1 else 0.0
    open_joints = [mech.joint_names[i] for i in range(mech.n_primary)
                   if not ld.returns_to_start(q[:, i])]
    if open_joints:
        warnings.append("the trajectory does not return to its start ("
                        + ", ".join(open_joints) + "): lives assume the duty cycle is repeated"
                        " as given, the return move is not counted")
    if duration <= 0:
        warnings.append("the trajectory has no duration: peak and static checks only")

    # ---- gears
    gs = mech.gears
    idlers = _idlers(mech)
    gears = {}
    for u, name in enumerate(gs.names):
        g = part.gear(name)
        geo = PairGeometry(kind=gs.kind[u], teeth=(int(gs.teeth[u, 0]), int(gs.teeth[u, 1])),
                           radius=(float(gs.radius_j[u]), float(gs.radius_k[u])),
                           cone=(float(gs.cone_j[u]), float(gs.cone_k[u])),
                           pressure_angle=float(np.arctan(gs.tan_pressure[u])),
                           module=g.module, face_width=g.face_width)
        idl = idlers.get(u, set())
        st = config.gear_settings(part, name, (0 in idl, 1 in idl))
        mats = config.gear_materials(part, name)
        rot_j, rot_k = q @ gs.rotation_j[u], q @ gs.rotation_k[u]
        rate_j = qd @ gs.rotation_j[u] if qd is not None else np.gradient(rot_j, t)
        tang = results.tangential[name]
        r = size_pair(geo, mats, st, t, tang, rot_j, rate_j, rot_k)
        r["links"] = [mech.link_names[gs.link_j[u]], mech.link_names[gs.link_k[u]]]
        r["missing"] = _gear_missing(name, g, mats, r)
        gears[name] = r
        histories["gears"][name] = {"tangential": tang}

    # ---- bearings
    bearings, unsized = {}, []
    for j, jname in enumerate(mech.joint_names):
        bspec = part.bearing(jname)
        if bspec is None or (bspec.moment is None and bspec.pair is None
                             and bspec.single is None):
            unsized.append(jname)
            continue
        st = config.bearing_settings(part, jname)
        r = size_joint(bspec, t, results.joint_force[:, j], results.joint_moment[:, j],
                       q[:, j], st)
        histories["bearings"][jname] = {k: b.pop("_P") for k, b in r["bearings"].items()}
        bearings[jname] = r

    # ---- motors
    motors = {}
    reflected = motor_inertia(mech, q)
    for a, aname in enumerate(mech.actuator_names):
        aspec = part.actuator(aname)
        limits = {k: getattr(aspec, k) for k in ("peak_torque", "continuous_torque",
                                                 "max_speed", "max_power")}
        rotor, rotor_src = rotor_inertia(mech, a, aspec)
        inertia = inertia_ratio(t, results.motor_torque[aname], reflected[:, a], rotor,
                                rotor_src, aspec.max_inertia_ratio)
        r = size_motor(t, results.motor_torque[aname], results.motor_speed[aname],
                       results.motor_power[aname], limits, inertia)
        r["joint"] = mech.joint_names[mech.actuator_joint[a]]
        r["missing"] = [f"actuators.{aname}.{k}" for k in r["missing"]]
        doubt = config.speed_doubt(aspec.max_speed)
        if doubt:
            r["warnings"].append(doubt)
            warnings.append(f"actuators.{aname}.max_speed: {doubt}")
        motors[aname] = r
        histories["motors"][aname] = {"torque": results.motor_torque[aname],
                                      "speed": results.motor_speed[aname], "limits": limits}

    reducers = size_reducers(mech, results, sizing.life_hours)   # sizing/reducers.py
    status, parts, summary, incomplete = verdict(gears, bearings, motors, unsized)
    status = merge_verdict(status, parts, summary, incomplete, reducers)
    data = {
        "grmtool": {"kind": "report", "version": VERSION},
        "mechanism": mech.name,
        "inputs": dict(inputs or {}),
        "duty_cycle": {"samples": int(t.shape[0]), "duration": duration,
                       "start": float(t[0]) if t.size else 0.0, "method": results.method,
                       "rates_derived": results.rates_derived,
                       "repeats_over_life": (sizing.life_hours * 3600.0 / duration
                                             if duration > 0 else None)},
        "settings": {k: {"value": getattr(sizing, k), "source": src[k]}
                     for k in type(sizing).keys()},
        "status": status,
        "parts": parts,
        "incomplete": incomplete,
        "summary": summary,
        "warnings": warnings,
        "gears": gears,
        "bearings": bearings,
        "motors": motors,
        **({"reducers": reducers} if reducers else {}),
        "not_sized": {"bearings": unsized},
    }
    return Report(data=clean(data), histories=histories)


def _gear_missing(name: str, g, mats, part: dict) -> list[str]:
    """The keys a gear pair lacks to be checked (empty when it was rated in full)."""
    out = []
    if g.face_width is None:
        out.append(f"gears.{name}.face_width")
    if g.material is None:
        out.append(f"gears.{name}.material")
    else:
        for side, mat in enumerate(mats):
            if mat is not None and mat.contact_allowable is None:
                key = "material" if side == 0 or g.material_k is None else "material_k"
                out.append(f"gears.{name}.{key}.contact_allowable")
    return list(dict.fromkeys(out))


def clean(x):
    """JSON-ready: numpy scalars to Python, non-finite floats to None (docs: null means
    unbounded or not applicable)."""
    if isinstance(x, dict):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return [clean(v) for v in x.tolist()]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x
