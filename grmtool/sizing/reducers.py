"""Reducer selection from the duty cycle (docs/sizing.md, "Reducers"): the procedure the
strain-wave and cycloidal makers publish, on the whole load history.

Per reducer, with T the output torque and n the output speed relative to the housing:

- average output torque, weighted by speed and time (i.e. by the output's revolutions,
  :func:`grmtool.sizing.loads.sample_revolutions`): ``T_av = (Σ |n_i| Δt_i |T_i|^p /
  Σ |n_i| Δt_i)^(1/p)`` with p = 3 (strain-wave) or 10/3 (cycloidal);
- average input speed ``|N| Σ |n_i| Δt_i / T_cycle`` (whole duty cycle, pauses included)
  and peak input speed, against ``max_input_speed_average`` / ``max_input_speed_peak``;
- the largest |T| of the duty cycle (start and stop) against ``repeated_peak_torque``,
  and against ``momentary_peak_torque`` (an emergency stop or a collision is checked only
  when the trajectory contains it; the report says so);
- life ``L = L_rated (T_rated / T_av)^p (n_rated / n_in,av)`` (hours, of the same basis
  L10 or L50 as ``rated_life``) against the required life, and the rated torque that
  would give the required life, ``T_av (L_req n_in,av / (L_rated n_rated))^(1/p)``.
"""
from __future__ import annotations

import math

import numpy as np

from . import loads as ld

LIFE_EXPONENT = {"strain_wave": 3.0, "cycloidal": 10.0 / 3.0}
REQUIRED = ("rated_torque", "rated_input_speed", "rated_life", "life_basis",
            "repeated_peak_torque", "momentary_peak_torque", "max_input_speed_average",
            "max_input_speed_peak")


def _check(value: float | None, limit: float | None) -> dict:
    if limit is None or value is None:
        return {"value": value, "limit": limit, "utilisation": None, "status": "incomplete"}
    u = value / limit
    return {"value": value, "limit": limit, "utilisation": u,
            "status": "pass" if u <= 1.0 else "fail"}


def size_reducer(name: str, kind: str | None, ratio: float, catalogue, life_required: float,
                 life_source: str, t: np.ndarray, torque: np.ndarray,
                 out_angle: np.ndarray, out_speed: np.ndarray, in_speed: np.ndarray) -> dict:
    """One reducer's catalogue check. torque (N,) N m output torque; out_angle (N,) rad
    output rotation relative to the housing; out_speed, in_speed (N,) rad/s. Returns a
    JSON-ready dict (docs/formats.md, report.json ``reducers.<name>``)."""
    cat = catalogue
    get = (lambda k: getattr(cat, k)) if cat is not None else (lambda k: None)
    missing = [f"reducers.{name}.kind"] if kind not in LIFE_EXPONENT else []
    missing += [f"reducers.{name}.catalogue.{k}" for k in REQUIRED if get(k) is None]
    duration = float(t[-1] - t[0]) if t.shape[0] > 1 else 0.0
    p = LIFE_EXPONENT.get(kind or "")
    revs = ld.sample_revolutions(out_angle)
    total_revs = float(revs.sum())
    t_av = ld.equivalent_load(torque, revs, p) if p is not None else None
    if t_av is not None and math.isnan(t_av):
        t_av = 0.0                                      # no output rotation: no wear
    n_in_av = abs(ratio) * total_revs * 2.0 * math.pi / duration if duration > 0 else None
    peak_t, peak_at = ld.peak(t, torque)
    peak_in, peak_in_at = ld.peak(t, in_speed)
    checks = {
        "repeated_peak_torque": _check(peak_t, get("repeated_peak_torque")),
        "momentary_peak_torque": _check(peak_t, get("momentary_peak_torque")),
        "max_input_speed_average": _check(n_in_av, get("max_input_speed_average")),
        "max_input_speed_peak": _check(peak_in, get("max_input_speed_peak")),
    }
    reasons: list[str] = []
    life = required_torque = None
    rated = [get(k) for k in ("rated_torque", "rated_input_speed", "rated_life")]
    if p is not None and None not in rated and n_in_av is not None:
        T_r, n_r, L_r = rated
        if t_av > 0 and n_in_av > 0:
            life = L_r * (T_r / t_av) ** p * (n_r / n_in_av)
            required_torque = t_av * (life_required * n_in_av / (L_r * n_r)) ** (1.0 / p)
        else:
            life, required_torque = math.inf, 0.0
        checks["life"] = {"value": life, "limit": life_required,
                          "utilisation": (life_required / life if life > 0 else math.inf),
                          "status": "pass" if life >= life_required else "fail"}
    else:
        checks["life"] = {"value": None, "limit": life_required, "utilisation": None,
                          "status": "incomplete"}
        if duration <= 0:
            reasons.append("the trajectory has no duration: no average speed, no life")
    for key, c in checks.items():
        if c["status"] == "fail":
            reasons.append(f"{key}: {c['value']:.4g} against {c['limit']:.4g}" if key != "life"
                           else f"life {c['value']:.4g} h < required {c['limit']:.4g} h")
    statuses = [c["status"] for c in checks.values()]
    status = "fail" if "fail" in statuses else ("incomplete" if missing or "incomplete" in statuses
                                                else "pass")
    notes = ["momentary_peak_torque is checked against the largest torque of this duty cycle:"
             " an emergency stop or a collision is checked only when the trajectory contains it"]
    return {
        "kind": kind, "ratio": ratio, "life_exponent": p, "life_basis": get("life_basis"),
        "torque": {"peak": peak_t, "peak_at": peak_at, "average": t_av,
                   "rms": ld.rms(t, torque)},
        "input_speed": {"peak": peak_in, "peak_at": peak_in_at, "average": n_in_av},
        "output_revolutions_per_duty": total_revs,
        "catalogue": {k: get(k) for k in REQUIRED},
        "life_hours": life, "life_hours_required": life_required,
        "life_hours_source": life_source,
        "required_rated_torque": required_torque,
        "checks": checks, "status": status, "missing": missing, "reasons": reasons,
        "notes": notes,
    }


def size_reducers(mech, results, life_default: float) -> dict:
    """Every reducer of ``mech`` over the duty cycle of ``results`` ({} without reducers)."""
    rs = mech.reducers
    if not rs.count or results.reducer_torque is None:
        return {}
    from ..dynamics.reducers import reducer_table
    t, q = results.t, results.joint_angle
    rate = results.joint_rate if results.joint_rate is not None else np.gradient(q, t, axis=0)
    table = reducer_table(mech, results.reducer_torque.array, rate)
    out = {}
    for r, name in enumerate(rs.names):
        rspec = mech.sizing.reducer(name)
        cat = rspec.catalogue
        own = cat.life_hours if cat is not None else None
        life, src = (own, f"reducers.{name}.catalogue.life_hours") if own is not None else (
            life_default, "sizing.life_hours")
        part = size_reducer(name, rspec.kind, float(rs.ratio[r]), cat, float(life), src, t,
                            table["output_torque"][:, r], q @ rs.rotation_out[r],
                            table["output_speed"][:, r], table["input_speed"][:, r])
        part["links"] = {"input": mech.link_names[rs.link_in[r]],
                         "output": mech.link_names[rs.link_out[r]],
                         "housing": mech.link_names[rs.housing[r]]}
        out[name] = part
    return out


def merge_verdict(status: str, parts: dict, summary: dict, incomplete: list,
                  reducers: dict) -> str:
    """Add the reducers to the report's verdict (the same rule as every part: fail if any
    fails, else incomplete if any was not checked in full); returns the new status."""
    if not reducers:
        return status
    counts = {"pass": 0, "fail": 0, "incomplete": 0}
    for name, part in reducers.items():
        key = f"reducers.{name}"
        counts[part["status"]] += 1
        parts[key] = part["status"]
        if part["status"] == "fail":
            summary["failing"].append(key)
        elif part["status"] == "incomplete":
            incomplete.append({"part": key, "missing": list(part["missing"]),
                               "reasons": list(part["reasons"])})
            summary["incomplete"].append(key)
    summary["reducers"] = counts
    new = "fail" if summary["failing"] else ("incomplete" if incomplete else "pass")
    summary["status"] = new
    return new


def _g(x, digits: int = 4) -> str:
    return "—" if x is None else ("∞" if isinstance(x, float) and math.isinf(x) else
                                  f"{x:.{digits}g}")


def reducer_table(data: dict) -> dict | None:
    """The reducers' table of the report (None without reducers)."""
    reds = data.get("reducers")
    if not reds:
        return None
    rpm = 30.0 / math.pi
    rows = []
    for name, p in reds.items():
        c = p["checks"]

        def vl(key, scale=1.0):
            v, lim = c[key]["value"], c[key]["limit"]
            v = None if v is None else v * scale
            return f"{_g(v)} / {_g(None if lim is None else lim * scale)}"
        rows.append([name, p["kind"] or "—", f"{p['ratio']:+g}", _g(p["torque"]["average"]),
                     vl("repeated_peak_torque"), vl("momentary_peak_torque"),
                     vl("max_input_speed_average", rpm), vl("max_input_speed_peak", rpm),
                     f"{_g(p['life_hours'])} / {_g(p['life_hours_required'])}"
                     + (f" ({p['life_basis']})" if p["life_basis"] else ""),
                     f"{_g(p['required_rated_torque'])} / {_g(p['catalogue']['rated_torque'])}",
                     p["status"]])
    return {"key": "reducers", "title": "reducers (makers' selection: speed- and time-weighted"
            " average torque, peaks, input speeds, rated life scaled to the duty cycle)",
            "terminal": [0, 3, 4, 5, 7, 8, 9, 10],
            "columns": ["reducer", "kind", "N", "T_av [N m]", "peak T / repeated limit [N m]",
                        "peak T / momentary limit [N m]", "avg input speed / limit [rpm]",
                        "peak input speed / limit [rpm]", "life / required [h]",
                        "required / rated torque [N m]", "status"],
            "rows": rows,
            "notes": [f"{n}: {r}" for n, p in reds.items() for r in p["reasons"]]
            + [f"{n}: lacks {', '.join(p['missing'])}" for n, p in reds.items() if p["missing"]]
            + ([next(iter(reds.values()))["notes"][0]] if reds else [])}


def reducer_details(name: str, p: dict) -> list[list[str]]:
    """Rows (quantity, value, note) of one reducer: every step of the selection."""
    rpm = 30.0 / math.pi
    c, cat = p["checks"], p["catalogue"]
    links = p.get("links", {})
    rows = [["kind, ratio N", f"{p['kind'] or '—'}, {p['ratio']:+g}",
             f"input {links.get('input', '')} → output {links.get('output', '')}, housing"
             f" {links.get('housing', '')}"]]
    rows.append(["average output torque T_av [N m]", _g(p["torque"]["average"]),
                 f"(Σ|n|Δt|T|^p / Σ|n|Δt)^(1/p), p = {_g(p['life_exponent'])}; over"
                 f" {_g(p['output_revolutions_per_duty'])} output rev per duty"])
    rows.append(["output torque peak / RMS [N m]",
                 f"{_g(p['torque']['peak'])} / {_g(p['torque']['rms'])}",
                 f"peak at t = {_g(p['torque']['peak_at'])} s"])
    rows.append(["input speed average / peak [rpm]",
                 f"{_g(p['input_speed']['average'] and p['input_speed']['average'] * rpm)} /"
                 f" {_g(p['input_speed']['peak'] * rpm)}",
                 "average over the whole duty cycle, pauses included"])
    for key in ("repeated_peak_torque", "momentary_peak_torque", "max_input_speed_average",
                "max_input_speed_peak"):
        scale = rpm if "speed" in key else 1.0
        v, lim = c[key]["value"], c[key]["limit"]
        rows.append([f"{key} [{'rpm' if scale != 1.0 else 'N m'}]",
                     f"{_g(None if v is None else v * scale)} / {_g(None if lim is None else lim * scale)}",
                     c[key]["status"] if lim is not None else "no limit given: not checked"])
    rows.append(["rating T_rated [N m] at n_rated [rpm], L_rated [h]",
                 f"{_g(cat['rated_torque'])} at {_g(cat['rated_input_speed'] and cat['rated_input_speed'] * rpm)},"
                 f" {_g(cat['rated_life'])}", f"life basis {cat['life_basis'] or '—'}"])
    rows.append(["life L [h] / required", f"{_g(p['life_hours'])} / {_g(p['life_hours_required'])}",
                 f"L_rated (T_rated/T_av)^p (n_rated/n_av); required from {p['life_hours_source']}"])
    rows.append(["required rated torque [N m]", _g(p["required_rated_torque"]),
                 "the T_rated that gives the required life at this duty"])
    return rows
