"""The HTML page of ``report`` (report.html): the verdict and the failing parts first, one
section per gear pair, bearing and motor (status colour, the load and its limit over the
cycle, the motor's torque-speed envelope), the 3-D view, the inputs, the settings and the
methods. Built from the report's data dict (what report.json is written from) and its
histories, with the page parts of :mod:`.reports`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .page import esc, write_page
from .reports import STATUS_CLASS, _badge, _g, _Page, _table, _view_section, stacked, thin_minmax


def report_status(data: dict) -> str:
    """The report's overall status: a top-level ``status`` where the report has one, else
    ``summary.status``."""
    s = data.get("status")
    if isinstance(s, dict):
        s = s.get("status")
    return str(s or data.get("summary", {}).get("status", "incomplete"))


def _reasons(part: dict) -> list[str]:
    out = []
    for r in part.get("reasons", []) or []:
        out.append(r if isinstance(r, str) else "; ".join(f"{k}: {v}" for k, v in r.items())
                   if isinstance(r, dict) else str(r))
    return out


def _gear_fig(t, hist, part, name) -> dict:
    hl = []
    for flank, sign, colour in (("positive", 1.0, "#d62728"), ("negative", -1.0, "#9467bd")):
        f = part.get("loads", {}).get("flanks", {}).get(flank, {})
        if not f.get("samples"):
            continue
        for key, dash in (("equivalent_bending", "dash"), ("equivalent_contact", "dot")):
            v = f.get(key)
            if v:
                hl.append((sign * v, f"{flank} flank, eq. {key.split('_')[1]} {v:.4g} N",
                           colour, dash))
    return stacked(t, [("tangential force Wt", "N", {f"{name} Wt": hist["tangential"]})],
                   f"gear pair {name}: tangential load and fatigue-equivalent loads",
                   hlines={0: hl}, height_per=260)


def _bearing_fig(t, p_hist, part, name) -> dict:
    """One panel per bearing (a pair may carry very different loads), each with its mean."""
    panels, hl = [], {}
    for i, (k, p) in enumerate(p_hist.items()):
        b = part["bearings"][k]
        panels.append((f"{k}: P", "N", {f"{k}: P ({b['type']})": p}))
        if b.get("P_mean"):
            hl[i] = [(b["P_mean"], f"{k}: mean P {b['P_mean']:.4g} N", "#444", "dash")]
    return stacked(t, panels, f"bearings of {name}: equivalent dynamic load", hlines=hl,
                   height_per=200)


def _motor_fig(hist, name) -> dict:
    """Torque-speed duty with the limit envelope."""
    from ..sizing.motors import envelope_torque
    from .figure import typed
    torque, speed, limits = hist["torque"], hist["speed"], hist["limits"]
    k = thin_minmax(np.arange(len(torque)), torque, 1500)
    traces = [{"type": "scatter", "mode": "lines", "name": "duty cycle", "x": typed(speed[k]),
               "y": typed(torque[k]), "line": {"color": "#1f77b4", "width": 1.4},
               "hovertemplate": "%{y:.4g} N m at %{x:.4g} rad/s<extra>duty</extra>"}]
    w_top = limits.get("max_speed") or max(float(np.abs(speed).max()) * 1.2, 1e-9)
    w = np.linspace(0.0, w_top, 200)
    env = envelope_torque(w, limits)
    if np.isfinite(env).any():
        env = np.where(np.isfinite(env), env, np.nan)
        ww = np.r_[-w[::-1], w, np.nan, -w[::-1], w]
        ee = np.r_[env[::-1], env, np.nan, -env[::-1], -env]
        traces.append({"type": "scatter", "mode": "lines", "name": "limit envelope",
                       "x": typed(ww), "y": typed(ee), "line": {"color": "#c62828", "width": 1.4},
                       "hovertemplate": "limit %{y:.4g} N m at %{x:.4g} rad/s<extra></extra>"})
    ct = limits.get("continuous_torque")
    if ct:
        traces.append({"type": "scatter", "mode": "lines", "name": f"continuous torque {ct:.4g} N m",
                       "x": [-w_top, w_top, None, -w_top, w_top], "y": [ct, ct, None, -ct, -ct],
                       "line": {"color": "#ff7f0e", "dash": "dash", "width": 1.2},
                       "hovertemplate": "continuous torque<extra></extra>"})
    axis = {"gridcolor": "#e4e7ec", "showline": True, "mirror": True, "linecolor": "#888",
            "zerolinecolor": "#bbb"}
    return {"data": traces, "layout": {
        "title": {"text": f"motor {name}: torque-speed duty and limits", "x": 0.01, "font": {"size": 14}},
        "xaxis": {**axis, "title": {"text": "speed [rad/s]"}},
        "yaxis": {**axis, "title": {"text": "torque [N m]"}},
        "height": 380, "margin": {"l": 70, "r": 20, "t": 40, "b": 50}, "plot_bgcolor": "white"}}


def report_page(report, res=None, methods: str = "") -> str:
    """The body of report.html: the report's data dict (what report.json is written from),
    its histories, and the Results (for the motor histories and the 3-D view; optional);
    ``methods``: the text of its "Methods" section (the writer's, sizing/write.py
    ``METHODS``: passed in, so that this page does not import its writer)."""
    from ..sizing.report import bearing_details, gear_details, motor_details, tables
    from ..sizing.reducers import reducer_details
    d, h = report.data, report.histories
    page = _Page()
    status = report_status(d)
    page.add(f"<h1>Sizing report: {esc(d.get('mechanism', ''))}</h1>")
    page.add('<nav><a href="#gears">gear pairs</a><a href="#bearings">bearings</a>'
             '<a href="#motors">motors</a><a href="#view">3-D view</a>'
             '<a href="#inputs">inputs and settings</a></nav>')
    groups = ("gears", "bearings", "motors", "reducers")
    counts = "; ".join(f"{g}: " + ", ".join(f"{v} {k}" for k, v in d["summary"][g].items() if v)
                       for g in groups if isinstance(d.get("summary", {}).get(g), dict))
    bad = []
    for g in groups:
        for name, part in d.get(g, {}).items():
            if part.get("status") in ("fail", "incomplete"):
                why = _reasons(part) or ["(no reason recorded)"]
                bad.append((part["status"], f"{g}.{name}", why))
    items = "".join(f"<li>{_badge(s)} <b>{esc(k)}</b>: {esc('; '.join(w))}</li>" for s, k, w in bad)
    page.add(f'<div class="verdict">Status: {_badge(status)} ({esc(counts or "nothing to size")})'
             + (f'<ul class="reasons">{items}</ul>' if items else "") + "</div>")
    for w in d.get("warnings", []):
        page.add(f'<p class="note">warning: {esc(w)}</p>')
    details = {"gears": ("Gear pairs", "gear pair", gear_details),
               "bearings": ("Bearings", "bearing of joint", bearing_details),
               "motors": ("Motors", "motor", motor_details),
               "reducers": ("Reducers", "reducer", reducer_details)}
    t = h.get("t")
    for table in tables(d):
        key = table["key"]
        title, single, det = details[key]
        page.add(f'<h2 id="{key}">{esc(title)}</h2><p class="note">{esc(table["title"])}.</p>')
        if table["rows"]:
            page.add(_table(table["columns"], table["rows"], status_col=len(table["columns"]) - 1))
        for note in table["notes"]:
            page.add(f'<p class="note">note: {esc(note)}</p>')
        for name, part in d.get(key, {}).items():
            st = str(part.get("status", "incomplete"))
            page.add(f'<div class="part {STATUS_CLASS.get(st, "info")}"><h3>{esc(single)}'
                     f" {esc(name)} {_badge(st)}</h3>")
            rs = _reasons(part)
            if rs:
                page.add('<ul class="reasons">' + "".join(f"<li>{esc(x)}</li>" for x in rs) + "</ul>")
            page.add(_table(["quantity", "value", "note"], det(name, part)))
            if t is not None and key == "gears" and name in h.get("gears", {}):
                page.plot(_gear_fig(t, h["gears"][name], part, name))
            elif t is not None and key == "bearings" and name in h.get("bearings", {}):
                page.plot(_bearing_fig(t, h["bearings"][name], part, name))
            elif key == "motors" and name in h.get("motors", {}):
                page.plot(_motor_fig(h["motors"][name], name))
                if res is not None and name in res.motor_torque.names:
                    page.plot(stacked(res.t, [
                        ("torque", "N m", {f"{name} torque": res.motor_torque[name]}),
                        ("speed", "rad/s", {f"{name} speed": res.motor_speed[name]}),
                        ("power", "W", {f"{name} power": res.motor_power[name]})],
                        f"motor {name}: torque, speed and power"))
            page.add("</div>")
    if res is not None:
        _view_section(page, res)
    page.add('<h2 id="inputs">Inputs and settings</h2>')
    rows = [[k, str(v)] for k, v in d.get("inputs", {}).items()]
    dc = d.get("duty_cycle", {})
    rows += [[f"duty cycle: {k}", _g(v) if isinstance(v, float) else str(v)] for k, v in dc.items()]
    page.add(_table(["input", "value"], rows))
    page.add("<h3>Settings (<code>sizing</code> of the mechanism file, or defaults)</h3>")
    page.add(_table(["key", "value", "source"],
                    [[k, str(v.get("value")), v.get("source", "")] for k, v in d.get("settings", {}).items()]))
    page.add("<h2>Methods</h2><pre style=\"white-space:pre-wrap\">" + esc(methods) + "</pre>")
    return page.html()


def write_report_html(report, folder: Path, res=None, methods: str = "") -> str:
    """Write report.html into ``folder``; returns its name."""
    body = report_page(report, res, methods)
    write_page(Path(folder) / "report.html", f"report: {report.data.get('mechanism', '')}", body)
    return "report.html"
