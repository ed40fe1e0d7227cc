"""The sizing report as text: the tables (title, columns, rows of text) that the terminal,
report.md and report.html render, and the per-part detail rows (every factor beside its
result). Reads the report's data only (:func:`grmtool.sizing.report.build_report`)."""
from __future__ import annotations

import math

from .reducers import reducer_table


def _g(x, scale: float = 1.0, digits: int = 4) -> str:
    """A number for a table cell; None is '∞' for a life or safety, '—' elsewhere."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x * scale:.{digits}g}"


def _inf(x, scale: float = 1.0) -> str:
    return "∞" if x is None else _g(x, scale)


def _gear_min(part: dict, key: str):
    vals = [f.get(key) for r in part.get("rating", {}).get("gears", {}).values()
            for f in r["flanks"].values() if key in f]
    vals = [v if v is not None else math.inf for v in vals]
    return min(vals) if vals else None


def tables(data: dict) -> list[dict]:
    """One table per part type: {"key", "title", "columns", "rows", "notes", "terminal"}
    (all text; "terminal": the indices of the columns a terminal shows, report.md shows
    them all)."""
    out = []
    rows = []
    for name, p in data["gears"].items():
        geo, lo = p["geometry"], p["loads"]
        lewis = [r.get("lewis_safety") for r in p.get("rating", {}).get("gears", {}).values()
                 if "lewis_safety" in r]
        lewis = min((v if v is not None else math.inf for v in lewis), default=None)
        s_f, s_h = _gear_min(p, "bending_safety"), _gear_min(p, "contact_safety")
        req = p.get("required", {})
        rows.append([
            name, p["kind"], f"{geo['teeth'][0]}:{geo['teeth'][1]}",
            _g(geo.get("module_used"), 1e3), _g(geo.get("face_width"), 1e3),
            f"{_g(lo['tangential']['peak'])} @ {_g(lo['tangential']['peak_at'], 1, 3)} s",
            _g(max((lo["flanks"][f].get("equivalent_bending") or 0.0) for f in lo["flanks"])),
            "—" if lewis is None else _inf(None if math.isinf(lewis) else lewis),
            "—" if s_f is None else _inf(None if math.isinf(s_f) else s_f),
            "—" if s_h is None else _inf(None if math.isinf(s_h) else s_h),
            "—" if s_h is None or math.isinf(s_h) else _g(s_h * s_h),
            _g(req.get("face_width_governing"), 1e3), _g(req.get("module_governing"), 1e3),
            p["status"]])
    out.append({"key": "gears", "title": "gear pairs (Lewis at the peak load; AGMA 2001 at the"
                " fatigue-equivalent load and life cycles)",
                "terminal": [0, 2, 5, 7, 8, 9, 11, 12, 13],
                "columns": ["pair", "kind", "teeth", "m [mm]", "b [mm]", "peak Wt [N]",
                            "Wt eq. bending [N]", "Lewis n [-]", "S_F [-]", "S_H [-]",
                            "S_H² [-]", "required b [mm]", "required m [mm]", "status"],
                "rows": rows,
                "notes": [f"{n}: {w}" for n, p in data["gears"].items() for w in p["warnings"]]
                + [f"{n}: {r}" for n, p in data["gears"].items() for r in p["reasons"]]})
    rows = []
    for jname, jb in data["bearings"].items():
        for key, b in jb["bearings"].items():
            label = "moment" if key == "moment" else key + (", locating" if b.get("locating")
                                                              else "")
            rows.append([
                jname, label, b["type"], "—" if key == "moment" else _g(b["at"], 1e3),
                _g(b["radial"]["peak"]), _g(b["axial"]["peak"]),
                _g(jb["reaction"]["tilt"]["peak"]), _g(b["P_mean"]), _g(b["P0_max"]),
                f"{_inf(b['L10h'])} / {_g(b['life_hours_target'])}",
                f"{_inf(b['s0'], 1)} / {_g(b['static_safety_required'])}",
                f"{_g(b['required_C'])} / {_g(b['required_C0'])}",
                f"{_g(b['C'])} / {_g(b['C0'])}", b["status"]])
    out.append({"key": "bearings", "title": "bearings (ISO 281 / ISO 76; mean load weighted by"
                " revolutions)",
                "terminal": [0, 1, 7, 9, 10, 11, 13],
                "columns": ["joint", "bearing", "type", "at [mm]", "Fr peak [N]", "Fa peak [N]",
                            "tilt peak [N m]", "P mean [N]", "P0 max [N]", "L10h / target [h]",
                            "s0 / required [-]", "required C / C0 [N]", "C / C0 [N]", "status"],
                "rows": rows,
                "notes": [f"{n}: {w}" for n, p in data["bearings"].items() for w in p["warnings"]]
                + [f"{n}: {w}" for n, p in data["bearings"].items() for w in p.get("reasons", [])]
                + ([f"no bearing arrangement given for: {', '.join(data['not_sized']['bearings'])}"]
                   if data["not_sized"]["bearings"] else [])})
    rows = []
    for aname, m in data["motors"].items():
        ch = m["checks"]

        def cell(key, value):
            lim = ch[key]["limit"]
            return f"{_g(value)} / {_g(lim)}" if lim is not None else _g(value)
        rpm = 30.0 / math.pi
        lim = ch["max_speed"]["limit"]
        speed_rpm = (f"{_g(m['speed']['peak'], rpm)} / {_g(lim, rpm)}" if lim is not None
                     else _g(m["speed"]["peak"], rpm))
        rows.append([aname, m["joint"], cell("peak_torque", m["torque"]["peak"]),
                     cell("continuous_torque", m["torque"]["rms"]),
                     cell("max_speed", m["speed"]["peak"]), speed_rpm,
                     cell("max_power", m["power"]["peak"]),
                     str(m["samples_outside_envelope"]), m["status"]])
    out.append({"key": "motors", "title": "motors (value / limit)",
                "terminal": [0, 2, 3, 4, 5, 6, 8],
                "columns": ["actuator", "joint", "peak torque [N m]", "RMS torque [N m]",
                            "peak speed [rad/s]", "peak speed [rpm]", "peak power [W]",
                            "samples outside envelope", "status"],
                "rows": rows,
                "notes": [f"{n}: {w}" for n, p in data["motors"].items() for w in p["warnings"]]})
    red = reducer_table(data)           # a mechanism with reducers (sizing/reducers.py)
    if red is not None:
        out.append(red)
    return out


def gear_details(name: str, p: dict) -> list[list[str]]:
    """Rows (quantity, value, note) of one gear pair: every factor beside its result."""
    rows = []
    geo, lo, st = p["geometry"], p["loads"], p["settings"]
    rows.append(["kind, teeth", f"{p['kind']}, {geo['teeth'][0]}:{geo['teeth'][1]}",
                 "links " + " → ".join(p["links"])])
    rows.append(["pitch radii [mm]", ", ".join(_g(r, 1e3) for r in geo["pitch_radius"]),
                 "from the model (mean point of a bevel pair)"])
    if p["kind"] == "bevel":
        rows.append(["cone angles [°]", ", ".join(_g(c) for c in geo["cone_angle_deg"]), ""])
        rows.append(["virtual teeth z/cos ψ", ", ".join(_g(z) for z in geo["virtual_teeth"]),
                     "Tredgold"])
        if "outer_cone_distance" in geo:
            rows.append(["outer cone distance R_e [mm]", _g(geo["outer_cone_distance"], 1e3),
                         f"b/R_e = {_g(geo['face_width_to_cone_distance'])} (≤ 1/3)"])
    notes = ["mean module"] if p["kind"] == "bevel" else []
    if geo.get("module_mismatch") is not None:
        notes.append(f"given {_g(geo['module_given'], 1e3)} mm"
                     f"{' (outer)' if p['kind'] == 'bevel' else ''}, mismatch"
                     f" {geo['module_mismatch']:+.2%}")
    else:
        notes.append("derived 2r/z")
    rows.append(["module used [mm]", _g(geo.get("module_used"), 1e3), "; ".join(notes)])
    if geo.get("face_width_pitches") is not None:
        rows.append(["face width [mm]", _g(geo["face_width"], 1e3),
                     f"{_g(geo['face_width_pitches'], 1, 3)} circular pitches" +
                     (" (3-5 usual)" if p["kind"] != "bevel" else "")])
    t = lo["tangential"]
    rows.append(["tangential load peak [N]", _g(t["peak"]), f"at t = {_g(t['peak_at'], 1, 4)} s;"
                 f" RMS {_g(t['rms'])} N"])
    for f, v in lo["flanks"].items():
        if v["samples"]:
            rows.append([f"{f} flank: peak / eq. bending / eq. contact [N]",
                         f"{_g(v['peak'])} / {_g(v['equivalent_bending'])} /"
                         f" {_g(v['equivalent_contact'])}",
                         f"{_g(v['cycles'])} rev of j per duty; exponents"
                         f" {st['bending_exponent']['value']}, {st['contact_exponent']['value']}"])
    rows.append(["cycles per duty (j, k)", f"{_g(lo['cycles_per_duty']['j'])},"
                 f" {_g(lo['cycles_per_duty']['k'])}",
                 f"× {_g(lo['duty_repeats'])} repeats over {st['life_hours']['value']:g} h"])
    rows.append(["pitch-line speed max [m/s]", _g(lo["pitch_line_speed_max"]), ""])
    rating = p.get("rating")
    if rating:
        rows.append(["K_v Barth", _g(rating["Kv_barth"]), f"finish {st['finish']['value']}"
                     f" ({st['finish']['source']})"])
        rows.append(["K_v AGMA", _g(rating["Kv"]), f"Q_v {st['quality']['value']}"
                     f" ({st['quality']['source']}), valid to {_g(rating['Kv_valid_up_to'])} m/s"])
        rows.append(["K_o", _g(st["overload"]["value"]), st["overload"]["source"] +
                     " (1: the load history is simulated)"])
        rows.append(["K_H", _g(rating["K_H"]), (st["load_distribution"]["source"]
                     if st["load_distribution"]["value"] is not None else
                     f"Eq. 14-30, mounting {st['mounting']['value']}, crowned"
                     f" {st['crowned']['value']}, centred {st['centred']['value']}")])
        rows.append(["K_B, K_T, Z_R", f"{_g(st['rim_thickness']['value'])},"
                     f" {_g(st['temperature']['value'])}, {_g(st['surface']['value'])}",
                     "defaults 1"])
        rows.append(["K_R", _g(rating["K_R"]), f"R = {st['reliability']['value']}"
                     f" ({st['reliability']['source']})"])
        rows.append(["Z_I, Z_E [√MPa]", f"{_g(rating['Z_I'])}, {_g(rating['Z_E'], 1e-3)}",
                     f"m_G = {_g(rating['gear_ratio'])}, pinion {rating['pinion']}"])
        if "hertz_stress_peak" in rating:
            rows.append(["Hertz stress at the peak / eq. loads [MPa]",
                         " / ".join([_g(rating["hertz_stress_peak"], 1e-6)] +
                                    [_g(v, 1e-6) for v in rating["hertz_stress"].values()]),
                         "two cylinders r sin φ under W_t/cos φ (= AGMA with every K = 1)"])
        for g, r in rating["gears"].items():
            rows.append([f"{g}: Y, J, K_s", f"{_g(r['Y'])}, {_g(r['J'])}, {_g(r['K_s'])}",
                         "J = Lewis Y unless factors.geometry is given"])
            rows.append([f"{g}: Lewis stress [MPa]", _g(r["lewis_stress"], 1e-6),
                         f"allowable {_g(r.get('lewis_allowable'), 1e-6)} MPa, n ="
                         f" {_inf(r.get('lewis_safety'))}"])
            for f, v in r["flanks"].items():
                rows.append([f"{g} {f}: σ_F / σ_H [MPa]", f"{_g(v['bending_stress'], 1e-6)} /"
                             f" {_g(v.get('contact_stress'), 1e-6)}",
                             f"N = {_g(v['cycles'])}, Y_N {_g(v.get('Y_N'))}, Z_N"
                             f" {_g(v.get('Z_N'))}, S_F {_inf(v.get('bending_safety'))},"
                             f" S_H {_inf(v.get('contact_safety'))}"])
    req = p.get("required")
    if req:
        rows.append(["required face width [mm]", _g(req["face_width_governing"], 1e3),
                     ", ".join(f"{k} {_g(v, 1e3)}" for k, v in req["face_width"].items())])
        rows.append([f"required {'module' if req['module_kind'] == 'module' else req['module_kind'] + ' module'} [mm]",
                     _g(req["module_governing"], 1e3), req["module_basis"]])
    return rows


def bearing_details(jname: str, jb: dict) -> list[list[str]]:
    rows = []
    mo = jb["motion"]
    rows.append(["arrangement", jb["arrangement"] + (f", spacing {_g(jb['spacing'], 1e3)} mm"
                                                     if "spacing" in jb else ""), ""])
    rows.append(["revolutions per duty", _g(mo["revolutions_per_duty"]),
                 f"equivalent speed {_g(mo['equivalent_speed_rpm'])} rpm"])
    rows.append(["reversals, swings [°]", f"{mo['reversals']}, {_g(mo['smallest_swing_deg'])}"
                 f" … {_g(mo['largest_swing_deg'])}",
                 f"critical swing {_g(mo['critical_swing_deg'])}° ({mo['critical_swing_rule']})"])
    for k in ("radial", "axial", "tilt"):
        r = jb["reaction"][k]
        rows.append([f"joint reaction {k} peak / RMS", f"{_g(r['peak'])} / {_g(r['rms'])}",
                     f"at t = {_g(r['peak_at'], 1, 4)} s"])
    for key, b in jb["bearings"].items():
        rows.append([f"{key}: {b['type']}", f"C {_g(b['C'])} N, C0 {_g(b['C0'])} N",
                     f"p = {_g(b['exponent'], 1, 4)}, load factor f_w = {_g(b.get('fw', 1.0))}"
                     " (P for the life)"])
        rows.append([f"{key}: dynamic rule", "", b["dynamic_rule"]])
        rows.append([f"{key}: P peak / P mean [N]", f"{_g(b['P_peak'])} / {_g(b['P_mean'])}",
                     "mean weighted by revolutions"])
        rows.append([f"{key}: L10 [10⁶ rev], L10h [h]", f"{_inf(b['L10'])}, {_inf(b['L10h'])}",
                     f"target {_g(b['life_hours_target'])} h ({jb['settings']['life_hours']['source']})"])
        rows.append([f"{key}: P0 max [N], s0", f"{_g(b['P0_max'])}, {_inf(b['s0'])}",
                     f"{b['static_rule']}; required {_g(b['static_safety_required'])}"
                     f" ({jb['settings']['static_safety']['source']})"])
        rows.append([f"{key}: required C, C0 [N]", f"{_g(b['required_C'])}, {_g(b['required_C0'])}",
                     ""])
    return rows


def motor_details(aname: str, m: dict) -> list[list[str]]:
    rows = [["joint", m["joint"], ""]]
    rows.append(["torque peak / RMS [N m]", f"{_g(m['torque']['peak'])} / {_g(m['torque']['rms'])}",
                 f"peak at t = {_g(m['torque']['peak_at'], 1, 4)} s; RMS time-weighted"])
    rows.append(["speed peak [rad/s]", _g(m["speed"]["peak"]), f"{_g(m['speed']['peak'], 30 / math.pi)} rpm"])
    rows.append(["power peak drive / regen [W]", f"{_g(m['power']['peak_drive'])} /"
                 f" {_g(m['power']['peak_regen'])}", ""])
    for k, c in m["checks"].items():
        rows.append([k, f"{_g(c['value'])} / {_g(c['limit'])}",
                     "no limit given" if c["limit"] is None else
                     "not checked" if c["utilisation"] is None else
                     f"{_g(c['utilisation'], 100, 3)} % of the limit"])
    inertia = m.get("inertia")
    if inertia is not None:
        ref = inertia["reflected"]
        rows.append(["reflected inertia min / max / at peak torque [kg m²]",
                     f"{_g(ref['min'])} / {_g(ref['max'])} / {_g(ref['at_peak_torque'])}",
                     "rotor, its gears and the load, the other motors held"])
        rows.append(["rotor inertia [kg m²]", _g(inertia["rotor_inertia"]), inertia["rotor_source"]])
        if inertia["ratio"] is not None:
            ra = inertia["ratio"]
            rows.append(["load / rotor inertia min / max / at peak torque",
                         f"{_g(ra['min'])} / {_g(ra['max'])} / {_g(ra['at_peak_torque'])}",
                         "limit " + _g(inertia["limit"]) if inertia["limit"] is not None
                         else "no max_inertia_ratio given"])
    return rows
