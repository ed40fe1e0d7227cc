"""Gear pair sizing from a tangential-load history (docs/sizing.md, section 2).

- Lewis bending stress with the Barth velocity factor (Shigley 10th ed., Eq. 14-4, 14-8;
  Lewis form factor of Table 14-2, 20° full-depth teeth);
- AGMA 2001-D04 bending and contact stress with its factor set (Shigley Eq. 14-15,
  14-16 and 14-27 … 14-38 in SI form);
- Hertz contact stress of two cylinders at the pitch point (external and internal);
- straight bevel pairs as their virtual (Tredgold) spur pair: virtual teeth z/cos ψ,
  mean module, face width checked against a third of the cone distance.

The scalar formulas are in :mod:`.gear_factors` (plain functions, testable by hand; also
reachable from here); :func:`size_pair` applies them to the load reduction of a whole duty
cycle and returns a dict.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import loads as ld
from .gear_factors import (BARTH, LEWIS_TEETH, LEWIS_Y, RACK_Y,  # noqa: F401 (the tables too)
                           agma_bending_stress, agma_contact_stress,
                           agma_dynamic_factor, barth_factor, bending_cycle_factor,
                           contact_cycle_factor, elastic_coefficient, hardness_ratio_factor,
                           hertz_contact_stress, lewis_form_factor, lewis_stress,
                           load_distribution_factor, pitting_geometry_factor,
                           reliability_factor, size_factor)
from .materials import Material

# --------------------------------------------------------------- a whole pair
@dataclass(frozen=True)
class PairGeometry:
    """Constant geometry of a pair [j, k] (SI): the pitch radii at the load point (the
    mean point of a bevel pair) and pitch cone angles come from the compiled model."""

    kind: str                       # "external" | "internal" | "bevel"
    teeth: tuple[int, int]
    radius: tuple[float, float]
    cone: tuple[float, float]       # rad
    pressure_angle: float           # rad
    module: float | None = None     # as given (outer module of a bevel pair)
    face_width: float | None = None


@dataclass(frozen=True)
class GearSettings:
    """How a pair is rated; ``sources`` says where each value came from."""

    quality: int = 8
    finish: str = "cut"
    mounting: str = "commercial"
    crowned: bool = False
    centred: bool = False
    overload: float = 1.0
    load_distribution: float | None = None
    rim_thickness: float = 1.0
    geometry: tuple[float, float] | None = None
    reliability: float = 0.99
    temperature: float = 1.0
    surface: float = 1.0
    bending_safety: float = 1.5
    contact_safety: float = 1.2
    bending_exponent: float = 8.7
    contact_exponent: float = 6.6
    life_hours: float = 20000.0
    reversal_threshold: float = 0.1
    idler: tuple[bool, bool] = (False, False)
    sources: dict = field(default_factory=dict)


REVERSED_BENDING = 0.7      # AGMA 2001: 70 % of S_t for fully reversed (idler) loading


@dataclass(frozen=True)
class _Tooth:
    """Geometry of the (virtual) spur pair a rating works on, at a scale."""

    m: float                 # module of the tooth section (mean module for bevel)
    b: float                 # face width
    z: tuple[float, float]   # (virtual) teeth
    r: tuple[float, float]   # (virtual) pitch radii
    pinion: int              # 0 (j) or 1 (k)
    internal: bool


def _tooth(geo: PairGeometry, b: float | None, scale: float = 1.0) -> _Tooth:
    zj, zk = geo.teeth
    pinion = 0 if zj <= zk else 1
    if geo.kind == "bevel":
        cj, ck = math.cos(geo.cone[0]), math.cos(geo.cone[1])
        z = (zj / cj, zk / ck)
        r = (geo.radius[0] / cj * scale, geo.radius[1] / ck * scale)
        m_mean = 2.0 * geo.radius[0] / zj
        if geo.module is not None and b is not None:   # outer module: mean = m_e R_m / R_e
            r_m = geo.radius[0] / math.sin(geo.cone[0])
            m_mean = geo.module * r_m / (r_m + b / scale / 2.0)
        return _Tooth(m_mean * scale, b, z, r, pinion, False)
    m = geo.module if geo.module is not None else 2.0 * geo.radius[0] / zj
    return _Tooth(m * scale, b, (float(zj), float(zk)), (geo.radius[0] * scale,
                                                         geo.radius[1] * scale),
                  pinion, geo.kind == "internal")


def _lewis_y(tooth: _Tooth, gear: int, geo: PairGeometry) -> tuple[float, str | None]:
    """Lewis Y of gear 0/1; a ring gear (internal pair) takes the rack value."""
    if tooth.internal and gear != tooth.pinion:
        return RACK_Y, None
    return lewis_form_factor(tooth.z[gear])


def _rate(geo: PairGeometry, mats: tuple[Material | None, Material | None],
          st: GearSettings, tooth: _Tooth, w_peak: float, flank_w: dict, v: float,
          cycles: dict, reversed_: tuple[bool, bool]) -> dict:
    """Every stress, factor and safety of the pair for this tooth geometry.

    w_peak: peak |W_t| (N); flank_w: {flank: {"bending": W_eq, "contact": W_eq}} (N);
    v: highest pitch-line speed (m/s); cycles: {flank: (N_j, N_k)} load cycles over the
    life; reversed_: (j, k) reversed bending."""
    b, m = tooth.b, tooth.m
    p, g = tooth.pinion, 1 - tooth.pinion
    m_g = tooth.z[g] / tooth.z[p]
    d_p = 2.0 * tooth.r[p]
    kv_barth = barth_factor(v, st.finish)
    kv, v_max = agma_dynamic_factor(v, st.quality)
    k_h = (st.load_distribution if st.load_distribution is not None else
           load_distribution_factor(b, d_p, st.mounting, st.crowned, st.centred))
    k_r = reliability_factor(st.reliability)
    z_i = pitting_geometry_factor(geo.pressure_angle, m_g, tooth.internal)
    both = mats[0] is not None and mats[1] is not None
    z_e = (elastic_coefficient(mats[0].elastic_modulus, mats[0].poisson,
                               mats[1].elastic_modulus, mats[1].poisson) if both else None)
    out = {"Kv_barth": kv_barth, "Kv": kv, "Kv_valid_up_to": v_max, "K_H": k_h, "K_R": k_r,
           "Z_I": z_i, "Z_E": z_e, "gear_ratio": m_g, "pinion": "jk"[p],
           "pinion_diameter": d_p, "gears": {}}
    if both:
        def hertz(w):
            return float(hertz_contact_stress(w, b, tooth.r[p], tooth.r[g], geo.pressure_angle,
                                              mats[p].elastic_modulus, mats[p].poisson,
                                              mats[g].elastic_modulus, mats[g].poisson,
                                              internal=tooth.internal))
        out["hertz_stress_peak"] = hertz(w_peak)
        out["hertz_stress"] = {f: hertz(w["contact"]) for f, w in flank_w.items()}
    k_common = st.overload * kv * k_h
    hb = [m_.hardness if (m_ is not None and m_.curve == "through-hardened") else None
          for m_ in mats]
    for gear in (0, 1):
        mat = mats[gear]
        y, _ = _lewis_y(tooth, gear, geo)
        j_factor = st.geometry[gear] if st.geometry is not None else y
        k_s = size_factor(b, m, y)
        k_bend = k_common * k_s * st.rim_thickness
        k_cont = k_common * k_s
        rev = REVERSED_BENDING if reversed_[gear] else 1.0
        z_w = hardness_ratio_factor(hb[p], hb[g], m_g) if gear == g else 1.0
        r = {"Y": y, "J": j_factor, "K_s": k_s, "reversed_factor": rev, "Z_W": z_w,
             "lewis_stress": float(lewis_stress(w_peak, b, m, y, kv_barth)),
             "agma_bending_stress_peak": float(agma_bending_stress(w_peak, b, m, j_factor,
                                                                   k_bend)),
             "flanks": {}}
        if z_e is not None:
            r["agma_contact_stress_peak"] = float(agma_contact_stress(
                w_peak, b, d_p, z_i, z_e, k_cont, st.surface))
        if mat is not None:
            s_t = mat.bending_allowable * rev
            r["lewis_allowable"] = s_t
            r["lewis_safety"] = s_t / r["lewis_stress"] if r["lewis_stress"] > 0 else math.inf
        for flank, wf in flank_w.items():
            n_life = cycles[flank][gear]
            f = {"cycles": n_life}
            f["bending_stress"] = float(agma_bending_stress(wf["bending"], b, m, j_factor, k_bend))
            if z_e is not None:
                f["contact_stress"] = float(agma_contact_stress(wf["contact"], b, d_p, z_i, z_e,
                                                                k_cont, st.surface))
            if mat is not None:
                y_n = bending_cycle_factor(n_life, mat)
                f["Y_N"] = y_n
                f["bending_allowable"] = mat.bending_allowable * y_n * rev / (st.temperature * k_r)
                f["bending_safety"] = (f["bending_allowable"] / f["bending_stress"]
                                       if f["bending_stress"] > 0 else math.inf)
                if z_e is not None and mat.contact_allowable is not None:
                    z_n = contact_cycle_factor(n_life, mat)
                    f["Z_N"] = z_n
                    f["contact_allowable"] = (mat.contact_allowable * z_n * z_w
                                              / (st.temperature * k_r))
                    f["contact_safety"] = (f["contact_allowable"] / f["contact_stress"]
                                           if f["contact_stress"] > 0 else math.inf)
            r["flanks"][flank] = f
        out["gears"]["jk"[gear]] = r
    return out


def _margins(rating: dict, st: GearSettings) -> dict[str, float]:
    """Smallest safety / required safety per criterion (≥ 1 passes); absent criteria are
    left out."""
    out: dict[str, list[float]] = {"lewis": [], "bending": [], "contact": []}
    for r in rating["gears"].values():
        if "lewis_safety" in r:
            out["lewis"].append(r["lewis_safety"] / st.bending_safety)
        for f in r["flanks"].values():
            if "bending_safety" in f:
                out["bending"].append(f["bending_safety"] / st.bending_safety)
            if "contact_safety" in f:
                out["contact"].append(f["contact_safety"] / st.contact_safety)
    return {k: min(v) for k, v in out.items() if v}


def _solve(fun, lo: float, hi: float, iters: int = 80) -> float | None:
    """Smallest x in [lo, hi] with fun(x) ≥ 1 for an increasing fun (geometric bisection);
    None if fun(hi) < 1."""
    if fun(hi) < 1.0:
        return None
    if fun(lo) >= 1.0:
        return lo
    for _ in range(iters):
        mid = math.sqrt(lo * hi)
        if fun(mid) >= 1.0:
            hi = mid
        else:
            lo = mid
    return hi


def size_pair(geo: PairGeometry, mats: tuple[Material | None, Material | None],
              st: GearSettings, t: np.ndarray, tangential: np.ndarray, rot_j: np.ndarray,
              rate_j: np.ndarray, rot_k: np.ndarray) -> dict:
    """Rate one gear pair over a duty cycle.

    t (N,) s; tangential (N,) N, the mesh's tangential force (its sign is the loaded flank:
    positive = the flank that k's gear pushes in the mesh frame's +y); rot_j, rot_k (N,)
    rad, rotation of each gear relative to the carrier; rate_j (N,) rad/s. Returns a
    JSON-ready dict (docs/formats.md, report.json ``gears.<pair>``)."""
    warnings: list[str] = []
    reasons: list[str] = []
    duration = float(t[-1] - t[0]) if t.shape[0] > 1 else 0.0
    repeats = st.life_hours * 3600.0 / duration if duration > 0 else 0.0
    w_j = ld.sample_revolutions(rot_j)
    w_k = ld.sample_revolutions(rot_k)
    exps = {"bending": st.bending_exponent, "contact": st.contact_exponent}
    overall = ld.reduce(t, np.abs(tangential), w_j, exps)
    fl = ld.flanks(t, tangential, w_j, exps)
    fl_k = ld.flanks(t, tangential, w_k, {})
    v = float(np.max(np.abs(rate_j))) * geo.radius[0] if rate_j.size else 0.0
    peaks = [fl["positive"]["peak"], fl["negative"]["peak"]]
    both_flanks = min(peaks) > st.reversal_threshold * max(max(peaks), 1e-300)
    reversed_ = (both_flanks or st.idler[0], both_flanks or st.idler[1])
    loaded = [f for f in ("positive", "negative") if fl[f]["samples"] > 0]
    cycles = {f: (fl[f]["cycles"] * repeats, fl_k[f]["cycles"] * repeats) for f in loaded}
    flank_w = {f: {"bending": fl[f]["equivalent_bending"], "contact": fl[f]["equivalent_contact"]}
               for f in loaded if fl[f]["cycles"] > 0 and repeats > 0}
    if reversed_[0] or reversed_[1]:
        why = ("the motion reverses, so both flanks carry load" if both_flanks else
               "an idler: each tooth is loaded on both flanks every revolution")
        warnings.append(f"reversed bending ({why}): {REVERSED_BENDING:.0%} of the bending"
                        " allowable is used")
    if not flank_w:
        warnings.append("the gears do not turn over the duty cycle (or it has no duration):"
                        " no fatigue check, the peak (Lewis) check only")

    # geometry and module
    zj, zk = geo.teeth
    m_derived = 2.0 * geo.radius[0] / zj
    geom = {"teeth": [zj, zk], "pitch_radius": list(geo.radius),
            "cone_angle_deg": [math.degrees(c) for c in geo.cone],
            "pressure_angle_deg": math.degrees(geo.pressure_angle),
            "module_given": geo.module, "face_width": geo.face_width}
    if geo.kind == "bevel":
        r_m = geo.radius[0] / math.sin(geo.cone[0])
        geom["mean_module_derived"] = m_derived
        geom["mean_cone_distance"] = r_m
        geom["virtual_teeth"] = [zj / math.cos(geo.cone[0]), zk / math.cos(geo.cone[1])]
        if geo.face_width is not None:
            r_e = r_m + geo.face_width / 2.0
            geom["outer_cone_distance"] = r_e
            geom["outer_module_derived"] = m_derived * r_e / r_m
            geom["face_width_to_cone_distance"] = geo.face_width / r_e
            if geo.face_width > r_e / 3.0 + 1e-12:
                warnings.append(f"face width {geo.face_width * 1e3:.4g} mm exceeds a third of the"
                                f" outer cone distance ({r_e / 3.0 * 1e3:.4g} mm)")
            m_outer = geo.module if geo.module is not None else geom["outer_module_derived"]
            if geo.face_width > 10.0 * m_outer + 1e-12:
                warnings.append(f"face width {geo.face_width * 1e3:.4g} mm exceeds 10 outer modules"
                                f" ({10.0 * m_outer * 1e3:.4g} mm)")
            if geo.module is not None:
                geom["module_mismatch"] = geo.module / geom["outer_module_derived"] - 1.0
    else:
        geom["module_derived"] = m_derived
        if geo.module is not None:
            geom["module_mismatch"] = geo.module / m_derived - 1.0
    if abs(geom.get("module_mismatch", 0.0)) > 0.01:
        warnings.append(f"the module given differs by {geom['module_mismatch']:+.1%} from the one"
                        " the pitch radius and teeth imply; the tooth checks use the module"
                        " given, the forces the pitch radius")
    if mats[0] is None or mats[1] is None:
        reasons.append("no material given: stresses only, no allowables")
    unrated = [gear for gear, mat in enumerate(mats) if mat is not None
               and mat.contact_allowable is None]
    if unrated:
        whose = "neither material has" if len(unrated) == 2 else f"{'jk'[unrated[0]]}'s material has"
        reasons.append(f"{whose} a contact rating (contact_allowable): the flanks (pitting)"
                       " are not checked")
    for gear, mat in enumerate(mats):
        if mat is not None and mat.hardness is not None and not 150 <= mat.hardness <= 400 \
                and mat.curve in ("through-hardened", "nitrided"):
            warnings.append(f"hardness {mat.hardness:g} HB is outside the AGMA fits (150-400 HB)")

    def tooth_at(b, scale=1.0):
        return _tooth(geo, b, scale)

    out = {"kind": geo.kind, "status": "pass", "reasons": reasons, "geometry": geom,
           "settings": _settings_dict(st),
           "materials": {"jk"[i]: (m_.as_dict() if m_ is not None else None)
                         for i, m_ in enumerate(mats)},
           "loads": {"tangential": overall, "flanks": fl,
                     "cycles_per_duty": {"j": float(np.sum(w_j)), "k": float(np.sum(w_k))},
                     "duty_repeats": repeats,
                     "reversed_bending": {"j": reversed_[0], "k": reversed_[1]},
                     "pitch_line_speed_max": v},
           "warnings": warnings}
    tooth0 = tooth_at(geo.face_width)
    geom["module_used"] = tooth0.m
    geom["circular_pitch"] = math.pi * tooth0.m
    for gear in (0, 1):
        _, warn = _lewis_y(tooth0, gear, geo)
        if warn:
            warnings.append(f"{'jk'[gear]}: {warn}")
    barth_max = BARTH[st.finish][2]
    if barth_max is not None and v > barth_max:
        warnings.append(f"pitch-line speed {v:.3g} m/s is beyond the Barth {st.finish} form's"
                        f" range ({barth_max:g} m/s)")
    w_peak = overall["peak"]
    if geo.face_width is not None:
        rating = _rate(geo, mats, st, tooth0, w_peak, flank_w, v, cycles, reversed_)
        out["rating"] = rating
        pitches = geo.face_width / (math.pi * tooth0.m)
        geom["face_width_pitches"] = pitches
        if geo.kind != "bevel" and not 3.0 <= pitches <= 5.0:
            warnings.append(f"face width is {pitches:.3g} circular pitches (3-5 is usual)")
        if v > rating["Kv_valid_up_to"]:
            warnings.append(f"pitch-line speed {v:.3g} m/s is beyond the AGMA K_v formula for"
                            f" Q_v {st.quality} ({rating['Kv_valid_up_to']:.3g} m/s)")
        margins = _margins(rating, st)
        out["margins"] = margins
        failing = [k for k, x in margins.items() if x < 1.0]
        if failing:
            out["status"] = "fail"
            reasons.extend(f"{k} safety below the required" for k in failing)
    else:
        reasons.append("no face_width given: required sizes only")
    if mats[0] is not None and mats[1] is not None and w_peak > 0:
        out["required"] = _required(geo, mats, st, w_peak, flank_w, v, cycles, reversed_)
    if reasons and out["status"] == "pass":
        out["status"] = "incomplete"
    return out


def _required(geo, mats, st, w_peak, flank_w, v, cycles, reversed_) -> dict:
    """The face width (at the module) and the module (at the face-width-to-module ratio,
    or 4 circular pitches without a face width) that just meet every criterion."""
    def margin(b, scale, crit):
        rating = _rate(geo, mats, st, _tooth(geo, b, scale), w_peak / scale, flank_w_scaled(scale),
                       v * scale, cycles, reversed_)
        return _margins(rating, st).get(crit, math.inf)

    def flank_w_scaled(scale):
        return {f: {k: x / scale for k, x in w.items()} for f, w in flank_w.items()}

    criteria = ["lewis", "bending", "contact"]
    present = _margins(_rate(geo, mats, st, _tooth(geo, geo.face_width or 0.01), w_peak, flank_w, v,
                             cycles, reversed_), st)
    criteria = [c for c in criteria if c in present]
    faces = {c: _solve(lambda b: margin(b, 1.0, c), 1e-5, 1.0) for c in criteria}
    m0 = _tooth(geo, geo.face_width).m
    ratio = (geo.face_width / m0) if geo.face_width is not None else 4.0 * math.pi
    modules = {}
    for c in criteria:
        s = _solve(lambda s_: margin(ratio * m0 * s_, s_, c), 1e-3, 1e3)
        modules[c] = None if s is None else s * (geo.module or m0)
    governing_b = max((x for x in faces.values() if x is not None), default=None)
    governing_m = max((x for x in modules.values() if x is not None), default=None)
    return {"face_width": faces, "face_width_governing": governing_b,
            "face_width_pitches": (governing_b / (math.pi * m0)) if governing_b else None,
            "module": modules, "module_governing": governing_m,
            "module_basis": ("same teeth and face width/module ratio"
                             f" {ratio:.4g}, same torques (pitch radii scale with the module)"),
            "module_kind": "outer" if geo.kind == "bevel" and geo.module is not None else
                           ("mean" if geo.kind == "bevel" else "module")}


def _settings_dict(st: GearSettings) -> dict:
    keys = ("quality", "finish", "mounting", "crowned", "centred", "overload", "load_distribution",
            "rim_thickness", "geometry", "reliability", "temperature", "surface", "bending_safety",
            "contact_safety", "bending_exponent", "contact_exponent", "life_hours",
            "reversal_threshold")
    out = {}
    for k in keys:
        v = getattr(st, k)
        out[k] = {"value": list(v) if isinstance(v, tuple) else v,
                  "source": st.sources.get(k, "default")}
    out["idler"] = {"value": list(st.idler), "source": "structure (one gear in two meshes)"}
    return out
