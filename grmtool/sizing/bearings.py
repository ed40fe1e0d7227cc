"""Bearing sizing from a joint's reaction history (docs/sizing.md, section 3).

The joint reaction (force f and moment m of the parent on the child, joint frame, about
the bearing centre) is mapped onto the arrangement:

- one moment bearing (crossed roller, four-point contact): F_r + 2M/d_p as the radial
  load, P = X (F_r + 2M/d_p) + Y F_a with the catalogue's X/Y switch;
- a pair of radial bearings at axial positions z₁ ≠ z₂: the transverse force and the
  tilting moment resolved into two radial forces (statics of a beam on two supports),
  the whole axial force to the locating bearing; a radial bearing never carries a moment.

Equivalent loads per ISO 281:2007 (X, Y, e) and ISO 76:2006 (X₀, Y₀); mean load over the
duty cycle weighted by revolutions (exponent 3 ball, 10/3 roller); L10 = (C/P)^p 10⁶ rev;
s₀ = C₀/P₀. Array code over samples.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import loads as ld

ROLLER = {"crossed-roller", "tapered-roller", "cylindrical-roller"}

# ISO 281:2007 Table 3, single-row radial (deep-groove) ball bearings, normal clearance
DG_F0FA_C0 = np.array([0.172, 0.345, 0.689, 1.03, 1.38, 2.07, 3.45, 5.17, 6.89])
DG_E = np.array([0.19, 0.22, 0.26, 0.28, 0.30, 0.34, 0.38, 0.42, 0.44])
DG_Y = np.array([2.30, 1.99, 1.71, 1.55, 1.45, 1.31, 1.15, 1.04, 1.00])
DG_X = 0.56
DG_F0_DEFAULT = 14.0

# ISO 281:2007 Table 3, single-row angular contact ball bearings (Fa/Fr > e); ISO 76 Y0
AC_ANGLE = np.array([20.0, 25.0, 30.0, 35.0, 40.0, 45.0])
AC_E = np.array([0.57, 0.68, 0.80, 0.95, 1.14, 1.34])
AC_X = np.array([0.43, 0.41, 0.39, 0.37, 0.35, 0.33])
AC_Y = np.array([1.00, 0.87, 0.76, 0.66, 0.57, 0.50])
AC_Y0 = np.array([0.42, 0.38, 0.33, 0.29, 0.26, 0.22])

# moment bearings: (e, X, Y for ratio <= e, X, Y for ratio > e, X0, Y0)
MOMENT = {
    "crossed-roller": (1.5, 1.0, 0.45, 0.67, 0.67, 1.0, 0.44),
    "four-point-contact": (0.95, 1.0, 0.66, 0.60, 1.07, 1.0, 0.58),
}
MOMENT_SOURCE = {
    "crossed-roller": "THK / IKO cross-roller ring catalogues: P = X(Fr + 2M/dp) + Y Fa, X=1,"
                      " Y=0.45 for Fa/(Fr + 2M/dp) <= 1.5, else X=Y=0.67; P0 = Fr + 2M/dp + 0.44 Fa",
    "four-point-contact": "ISO 281 double-row angular contact, 35° (as SKF QJ four-point contact"
                          " bearings): X=1, Y=0.66 for Fa/Fr' <= 0.95, else X=0.60, Y=1.07;"
                          " ISO 76: P0 = Fr' + 0.58 Fa; Fr' = Fr + 2M/dp",
}


def life_exponent(kind: str) -> float:
    """p = 3 for ball bearings, 10/3 for roller bearings (ISO 281)."""
    return 10.0 / 3.0 if kind in ROLLER else 3.0


def _ratio(fa: np.ndarray, fr: np.ndarray) -> np.ndarray:
    """Fa/Fr, +inf where Fr = 0 < Fa and 0 where both are 0."""
    return np.divide(fa, fr, out=np.where(fa > 0, np.inf, 0.0), where=fr > 0)


def dynamic_load(kind: str, fr: np.ndarray, fa: np.ndarray, *, c0: float = 1.0,
                 angle: float | None = None, f0: float | None = None) -> tuple[np.ndarray, str]:
    """Equivalent dynamic load P (N,) of a radial (or moment-converted) load history and
    the rule used. ``angle`` in rad; ``fr`` already includes 2M/d_p for a moment bearing."""
    fr, fa = np.asarray(fr, dtype=float), np.asarray(fa, dtype=float)
    r = _ratio(fa, fr)
    if kind in MOMENT:
        e, x1, y1, x2, y2, _, _ = MOMENT[kind]
        return np.where(r <= e, x1 * fr + y1 * fa, x2 * fr + y2 * fa), MOMENT_SOURCE[kind]
    if kind == "deep-groove":
        f0 = DG_F0_DEFAULT if f0 is None else f0
        q = f0 * fa / c0
        e = np.interp(q, DG_F0FA_C0, DG_E)
        y = np.interp(q, DG_F0FA_C0, DG_Y)
        rule = (f"ISO 281 Table 3, deep-groove: e and Y interpolated in f0·Fa/C0 (f0 = {f0:g},"
                " clamped to the table), X = 0.56, Y as tabulated for Fa/Fr > e, else P = Fr")
        return np.where(r > e, DG_X * fr + y * fa, fr), rule
    if kind == "angular-contact":
        deg = math.degrees(angle)
        e, x, y = (float(np.interp(deg, AC_ANGLE, t)) for t in (AC_E, AC_X, AC_Y))
        rule = (f"ISO 281 Table 3, single-row angular contact {deg:.4g}°: e = {e:.3g}, X = {x:.3g},"
                f" Y = {y:.3g} for Fa/Fr > e, else P = Fr")
        return np.where(r > e, x * fr + y * fa, fr), rule
    if kind == "tapered-roller":
        e = 1.5 * math.tan(angle)
        y = 0.4 / math.tan(angle)
        rule = (f"ISO 281 single-row roller, α = {math.degrees(angle):.4g}°: e = 1.5 tan α ="
                f" {e:.3g}, X = 0.4, Y = 0.4 cot α = {y:.3g} for Fa/Fr > e, else P = Fr")
        return np.where(r > e, 0.4 * fr + y * fa, fr), rule
    if kind == "cylindrical-roller":
        return fr.copy(), "cylindrical roller: P = Fr (no axial load)"
    raise ValueError(f"unknown bearing type {kind!r}")


def static_load(kind: str, fr: np.ndarray, fa: np.ndarray, *,
                angle: float | None = None) -> tuple[np.ndarray, str]:
    """Equivalent static load P0 (N,) per ISO 76 (moment bearings: the catalogue rule)."""
    fr, fa = np.asarray(fr, dtype=float), np.asarray(fa, dtype=float)
    if kind in MOMENT:
        _, _, _, _, _, x0, y0 = MOMENT[kind]
        return x0 * fr + y0 * fa, f"P0 = {x0:g} Fr' + {y0:g} Fa"
    if kind == "deep-groove":
        return np.maximum(0.6 * fr + 0.5 * fa, fr), "ISO 76: P0 = max(0.6 Fr + 0.5 Fa, Fr)"
    if kind == "angular-contact":
        y0 = float(np.interp(math.degrees(angle), AC_ANGLE, AC_Y0))
        return np.maximum(0.5 * fr + y0 * fa, fr), f"ISO 76: P0 = max(0.5 Fr + {y0:.3g} Fa, Fr)"
    if kind == "tapered-roller":
        y0 = 0.22 / math.tan(angle)
        return (np.maximum(0.5 * fr + y0 * fa, fr),
                f"ISO 76: P0 = max(0.5 Fr + 0.22 cot α Fa, Fr), 0.22 cot α = {y0:.3g}")
    if kind == "cylindrical-roller":
        return fr.copy(), "ISO 76: P0 = Fr"
    raise ValueError(f"unknown bearing type {kind!r}")


def resolve_pair(force: np.ndarray, moment: np.ndarray, z1: float,
                 z2: float) -> tuple[np.ndarray, np.ndarray]:
    """Radial force vectors (N, 2) on two bearings at z1, z2 on the joint axis that carry
    the transverse force (fx, fy) and the moment (mx, my) about the origin:
    F1 + F2 = f, z1 × F1 + z2 × F2 = m, i.e. my = z1 F1x + z2 F2x, −mx = z1 F1y + z2 F2y."""
    f = np.asarray(force, dtype=float)
    m = np.asarray(moment, dtype=float)
    L = z2 - z1
    f1 = np.stack([(z2 * f[:, 0] - m[:, 1]) / L, (z2 * f[:, 1] + m[:, 0]) / L], axis=-1)
    f2 = np.stack([(m[:, 1] - z1 * f[:, 0]) / L, (-m[:, 0] - z1 * f[:, 1]) / L], axis=-1)
    return f1, f2


def mean_load(p: np.ndarray, weights: np.ndarray, exponent: float) -> float:
    """P_m = (Σ w P^p / Σ w)^(1/p) (ISO 281 section 7 / variable load), revolutions w."""
    return ld.equivalent_load(p, weights, exponent)


def life(c: float, p_mean: float, exponent: float) -> float:
    """L10 in 10⁶ revolutions, (C/P)^p; +inf when P = 0."""
    if not p_mean > 0:
        return math.inf
    return float((c / p_mean) ** exponent)


@dataclass(frozen=True)
class BearingSettings:
    life_hours: float
    static_safety: float
    sources: dict


def _motion(angle: np.ndarray, t: np.ndarray, elements: int | None,
            critical: float | None) -> tuple[dict, np.ndarray]:
    """Revolutions, equivalent speed and oscillation of the joint (swings in degrees)."""
    w = ld.sample_revolutions(angle)
    revs = float(np.sum(w))
    duration = float(t[-1] - t[0]) if t.shape[0] > 1 else 0.0
    sw = ld.swings(angle)
    swings_deg = np.degrees(sw["swings"])
    out = {"revolutions_per_duty": revs, "duration": duration,
           "equivalent_speed_rpm": revs / duration * 60.0 if duration > 0 else 0.0,
           "reversals": sw["reversals"],
           "largest_swing_deg": float(swings_deg.max()) if swings_deg.size else 0.0,
           "smallest_swing_deg": float(swings_deg.min()) if swings_deg.size else 0.0,
           "oscillating": sw["reversals"] > 0}
    crit = critical
    if crit is None and elements:
        crit = 720.0 / elements
    out["critical_swing_deg"] = crit
    out["critical_swing_rule"] = ("given in the file" if critical is not None else
                                  f"720°/Z, Z = {elements} rolling elements" if elements else
                                  "not checked: give the number of rolling elements (elements)")
    if crit is not None and swings_deg.size:
        below = swings_deg < crit
        out["swings_below_critical"] = int(below.sum())
        out["share_below_critical"] = float(swings_deg[below].sum() / max(swings_deg.sum(), 1e-300))
        out["fretting_risk"] = bool(out["largest_swing_deg"] < crit)
    return out, w


def _one(kind: str, c: float, c0: float, fr: np.ndarray, fa: np.ndarray, t: np.ndarray,
         w: np.ndarray, st: BearingSettings, revs_per_hour: float, *, angle=None, f0=None,
         fw: float = 1.0, extra: dict | None = None) -> dict:
    """Rate one bearing under radial/axial histories (N,). ``fw``: the catalogue load
    factor, P = f_w (X F_r + Y F_a) for the life (the static check uses P0 as it is)."""
    p_exp = life_exponent(kind)
    p, rule = dynamic_load(kind, fr, fa, c0=c0, angle=angle, f0=f0)
    if fw != 1.0:
        p = fw * p
        rule = f"f_w = {fw:g} times ({rule})"
    p0, rule0 = static_load(kind, fr, fa, angle=angle)
    p_mean = mean_load(p, w, p_exp)
    p_peak, p_at = ld.peak(t, p)
    p0_max, p0_at = ld.peak(t, p0)
    rotating = revs_per_hour > 0 and np.isfinite(p_mean)
    l10 = life(c, p_mean, p_exp) if rotating else math.inf
    l10h = l10 * 1e6 / revs_per_hour if rotating else math.inf
    s0 = c0 / p0_max if p0_max > 0 else math.inf
    l_req = st.life_hours * revs_per_hour / 1e6
    out = {"type": kind, "C": c, "C0": c0, "exponent": p_exp, "fw": fw,
           "radial": ld.reduce(t, fr, w, {"life": p_exp}),
           "axial": ld.reduce(t, fa, w, {"life": p_exp}),
           "dynamic_rule": rule, "static_rule": rule0,
           "P_peak": p_peak, "P_peak_at": p_at,
           "P_mean": p_mean if rotating else None,
           "P0_max": p0_max, "P0_max_at": p0_at,
           "L10": l10, "L10h": l10h, "life_hours_target": st.life_hours,
           "s0": s0, "static_safety_required": st.static_safety,
           "required_C": p_mean * l_req ** (1.0 / p_exp) if rotating else 0.0,
           "required_C0": st.static_safety * p0_max}
    if extra:
        out.update(extra)
    checks = {"life": l10h >= st.life_hours, "static": s0 >= st.static_safety}
    out["checks"] = checks
    out["status"] = "pass" if all(checks.values()) else "fail"
    out["_P"] = p                              # histories for plots (dropped from JSON)
    return out


def size_joint(arrangement, t: np.ndarray, force: np.ndarray, moment: np.ndarray,
               angle: np.ndarray, st: BearingSettings, angle_to_rad: float = 1.0) -> dict:
    """Rate a joint's bearing arrangement (a :class:`~grmtool.model.sizing_part.BearingPart`
    with ``moment``, ``pair`` or ``single``; contact angles times ``angle_to_rad`` are rad)
    over the duty cycle.

    force (N, 3) N, moment (N, 2) N m: the joint reaction in the joint frame about the
    bearing centre; angle (N,) rad: the joint angle. Returns a JSON-ready dict
    (docs/formats.md, report.json ``bearings.<joint>``)."""
    force = np.asarray(force, dtype=float)
    moment = np.asarray(moment, dtype=float)
    fr = np.hypot(force[:, 0], force[:, 1])
    fa = np.abs(force[:, 2])
    tilt = np.hypot(moment[:, 0], moment[:, 1])
    warnings: list[str] = []
    single = getattr(arrangement, "single", None)
    if arrangement.moment is not None:
        elements = arrangement.moment.elements
    elif single is not None:
        elements = single.elements
    else:
        elements = min((b.elements for b in arrangement.pair if b.elements), default=None)
    motion, w = _motion(angle, t, elements, None)
    duration = motion["duration"]
    revs_per_hour = motion["revolutions_per_duty"] / duration * 3600.0 if duration > 0 else 0.0
    if revs_per_hour == 0:
        warnings.append("the joint does not turn over the duty cycle: static check only")
    if motion.get("fretting_risk"):
        warnings.append(f"every swing is below the critical swing ({motion['critical_swing_deg']:.3g}°):"
                        " the rolling elements do not roll over each other's tracks, L10 does not"
                        " hold and fretting (false brinelling) is a risk")
    elif motion.get("swings_below_critical"):
        warnings.append(f"{motion['swings_below_critical']} swing(s) below the critical swing"
                        f" ({motion['critical_swing_deg']:.3g}°), {motion['share_below_critical']:.0%}"
                        " of the rotation: fretting risk there")
    rw = {"life": 3.0}
    kind = ("moment" if arrangement.moment is not None else
            "single" if single is not None else "pair")
    out = {"arrangement": kind,
           "reaction": {"radial": ld.reduce(t, fr, w, rw), "axial": ld.reduce(t, fa, w, rw),
                        "tilt": ld.reduce(t, tilt, w, rw)},
           "motion": motion, "settings": {
               "life_hours": {"value": st.life_hours, "source": st.sources.get("life_hours", "default")},
               "static_safety": {"value": st.static_safety,
                                 "source": st.sources.get("static_safety", "default")}},
           "warnings": warnings, "reasons": [], "bearings": {}}
    if arrangement.moment is not None:
        mb = arrangement.moment
        fr_eff = fr + 2.0 * tilt / mb.pitch_diameter
        b = _one(mb.type, mb.C, mb.C0, fr_eff, fa, t, w, st, revs_per_hour, fw=mb.fw,
                 extra={"pitch_diameter": mb.pitch_diameter,
                        "radial_with_moment": ld.reduce(t, fr_eff, w, {"life": life_exponent(mb.type)})})
        out["bearings"]["moment"] = b
    elif single is not None:
        ang = single.angle * angle_to_rad if single.angle is not None else None
        fa_1 = np.zeros_like(fa) if single.type == "cylindrical-roller" else fa
        b = _one(single.type, single.C, single.C0, fr, fa_1, t, w, st, revs_per_hour,
                 angle=ang, f0=single.f0, fw=single.fw,
                 extra={"at": 0.0, "locating": single.type != "cylindrical-roller",
                        "f0": (single.f0 or DG_F0_DEFAULT) if single.type == "deep-groove"
                        else None})
        # what a single radial bearing cannot carry fails it, loudly
        scale = 1e-9 * (1.0 + (float(np.max(np.abs(force))) if force.size else 0.0))
        tilt_peak = float(tilt.max()) if tilt.size else 0.0
        if tilt_peak > scale:
            b["checks"]["moment"] = False
            b["status"] = "fail"
            out["reasons"].append(
                f"a single radial bearing carries no tilting moment; the joint's peaks at"
                f" {tilt_peak:.4g} N m: give a moment bearing or a pair")
        fa_peak = float(fa.max()) if fa.size else 0.0
        if single.type == "cylindrical-roller" and fa_peak > scale:
            b["checks"]["axial"] = False
            b["status"] = "fail"
            out["reasons"].append(
                f"a cylindrical roller bearing takes no axial load; the joint's peaks at"
                f" {fa_peak:.4g} N: give a bearing that locates")
        out["bearings"]["single"] = b
    else:
        b1, b2 = arrangement.pair
        f1, f2 = resolve_pair(force[:, :2], moment, b1.at, b2.at)
        for key, spec, fvec in (("1", b1, f1), ("2", b2, f2)):
            fr_i = np.hypot(fvec[:, 0], fvec[:, 1])
            fa_i = fa if spec.locating else np.zeros_like(fa)
            ang = spec.angle * angle_to_rad if spec.angle is not None else None
            out["bearings"][key] = _one(spec.type, spec.C, spec.C0, fr_i, fa_i, t, w, st,
                                        revs_per_hour, angle=ang, f0=spec.f0, fw=spec.fw,
                                        extra={"at": spec.at, "locating": spec.locating,
                                               "f0": (spec.f0 or DG_F0_DEFAULT)
                                               if spec.type == "deep-groove" else None})
        out["spacing"] = abs(b2.at - b1.at)
    statuses = [b["status"] for b in out["bearings"].values()]
    out["status"] = "pass" if all(s == "pass" for s in statuses) else "fail"
    return out
