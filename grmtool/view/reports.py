"""The HTML page of ``analyze`` (analysis.html), and the parts it shares with the page of
``report`` (:mod:`.report_page`): the verdict first, one section per motor, gear pair and
bearing (status colour), interactive plots (zoom, hover with units), the 3-D view, the
inputs and settings.

Rendered from the data the JSON files are written from (summary dict, report data dict);
plotted series are thinned for display (min and max of each bucket kept, so peaks stay);
the data files are never thinned.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .page import esc, figure_div, write_page

PLOT_BUCKETS = 1000          # a plotted series keeps at most 2 samples per bucket
VIEW_FRAMES_PAGE = 80        # poses on a report page's 3-D slider
STATUS_CLASS = {"pass": "pass", "fail": "fail", "incomplete": "incomplete"}
SERIES_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                  "#e377c2", "#17becf"]


# ------------------------------------------------------------------ thinning, figures
def thin_minmax(t: np.ndarray, y: np.ndarray, buckets: int = PLOT_BUCKETS) -> np.ndarray:
    """Indices of a display copy of ``y``: every sample when short, else the first, the
    last, and the min and max of each of ``buckets`` equal runs (peaks are kept)."""
    N = y.shape[0]
    if N <= 2 * buckets:
        return np.arange(N)
    edges = np.linspace(0, N, buckets + 1).astype(int)
    size = int(np.max(np.diff(edges)))
    starts = edges[:-1]
    lens = np.diff(edges)
    idx = starts[:, None] + np.arange(size)[None, :]
    valid = np.arange(size)[None, :] < lens[:, None]
    idx = np.where(valid, idx, starts[:, None])
    block = y[idx]
    lo = np.take_along_axis(idx, np.argmin(block, axis=1)[:, None], axis=1)[:, 0]
    hi = np.take_along_axis(idx, np.argmax(block, axis=1)[:, None], axis=1)[:, 0]
    return np.unique(np.r_[0, lo, hi, N - 1])


def _series(t, y, name, unit, colour, dash=None, axis=1) -> dict:
    from .figure import typed
    k = thin_minmax(t, y)
    ax = "" if axis == 1 else str(axis)
    return {"type": "scatter", "mode": "lines", "name": name, "x": typed(t[k]), "y": typed(y[k]),
            "xaxis": f"x{ax}", "yaxis": f"y{ax}",
            "line": {"color": colour, "width": 1.4, **({"dash": dash} if dash else {})},
            "hovertemplate": f"{esc(name)}: %{{y:.4g}} {unit}<br>t = %{{x:.4g}} s<extra></extra>"}


def stacked(t: np.ndarray, panels: list[tuple[str, str, dict]], title: str,
            hlines: dict | None = None, height_per: int = 170) -> dict:
    """A figure of panels stacked over one time axis, each with its own y axis:
    ``panels`` = [(label, unit, {series name: values})]; ``hlines`` = {panel index:
    [(value, label, colour, dash)]} horizontal reference lines."""
    n = len(panels)
    gap = 0.06
    h = (1.0 - gap * (n - 1)) / n
    traces, layout = [], {}
    c = 0
    for p, (label, unit, series) in enumerate(panels):
        axis = p + 1
        for name, y in series.items():
            traces.append(_series(t, np.asarray(y, dtype=float), name, unit,
                                  SERIES_COLOURS[c % len(SERIES_COLOURS)], axis=axis))
            c += 1
        for value, lab, colour, dash in (hlines or {}).get(p, []):
            ax = "" if axis == 1 else str(axis)
            traces.append({"type": "scatter", "mode": "lines", "name": lab,
                           "x": [float(t[0]), float(t[-1])], "y": [value, value],
                           "xaxis": f"x{ax}", "yaxis": f"y{ax}",
                           "line": {"color": colour, "width": 1.2, "dash": dash},
                           "hovertemplate": f"{esc(lab)}<extra></extra>"})
        top = 1.0 - p * (h + gap)
        key = "" if axis == 1 else str(axis)
        layout[f"yaxis{key}"] = {"domain": [top - h, top], "title": {"text": f"{label} [{unit}]"},
                                 "zeroline": True, "zerolinecolor": "#bbb", "anchor": f"x{key}"}
        layout[f"xaxis{key}"] = {"anchor": f"y{key}", "matches": "x" if axis > 1 else None,
                                 "showticklabels": p == n - 1,
                                 "title": {"text": "t [s]"} if p == n - 1 else None}
        layout[f"xaxis{key}"] = {k: v for k, v in layout[f"xaxis{key}"].items() if v is not None}
    layout.update({"title": {"text": title, "x": 0.01, "font": {"size": 14}},
                   "height": 110 + height_per * n, "margin": {"l": 70, "r": 20, "t": 40, "b": 80},
                   "hovermode": "x unified",
                   "legend": {"orientation": "h", "yref": "container", "y": 0.0,
                              "yanchor": "bottom", "x": 0.0},
                   "plot_bgcolor": "white"})
    for k, v in layout.items():
        if k.startswith(("xaxis", "yaxis")):
            v.update({"gridcolor": "#e4e7ec", "linecolor": "#888", "mirror": True,
                      "showline": True})
    return {"data": traces, "layout": layout}


class _Page:
    """Collects sections and numbers the plot divs."""

    def __init__(self):
        self.parts: list[str] = []
        self.n = 0

    def add(self, html: str) -> None:
        self.parts.append(html)

    def plot(self, fig: dict) -> None:
        self.n += 1
        self.add(figure_div(fig, f"plot{self.n}"))

    def html(self) -> str:
        return "\n".join(self.parts)


def _table(columns, rows, status_col: int | None = None) -> str:
    out = ["<table><tr>" + "".join(f"<th>{esc(c)}</th>" for c in columns) + "</tr>"]
    for row in rows:
        cells = []
        for i, c in enumerate(row):
            if status_col is not None and i == status_col and str(c) in STATUS_CLASS:
                cells.append(f'<td><span class="badge {STATUS_CLASS[str(c)]}">{esc(c)}</span></td>')
            else:
                cells.append(f"<td>{esc(c)}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return "".join(out) + "</table>"


def _g(x, digits=4) -> str:
    if x is None:
        return "—"
    if isinstance(x, float) and not math.isfinite(x):
        return "∞"
    return f"{x:.{digits}g}" if isinstance(x, (int, float)) else str(x)


def _badge(status: str) -> str:
    return f'<span class="badge {STATUS_CLASS.get(status, "info")}">{esc(status)}</span>'


def _view_section(page: _Page, res) -> None:
    """The 3-D view moved by the analysed trajectory."""
    from . import view_body, view_scene
    mech = res.mechanism
    theta = res.joint_angle[:, : mech.n_primary] if res.joint_angle is not None else None
    scene = view_scene(mech, res.t if theta is not None else None, theta, VIEW_FRAMES_PAGE)
    page.add('<h2 id="view">3-D view</h2>')
    page.n += 1
    page.add(view_body(mech, scene, f"plot{page.n}"))


# ------------------------------------------------------------------ analysis.html
def analysis_verdict(summary: dict) -> tuple[str, list[str]]:
    """('pass' | 'incomplete', reasons) of the analysis' own checks: the power balance
    (residual below 1e-9 of the largest motor power, model.md check 2) and the sign
    consistency of the simultaneous method."""
    reasons = []
    r = summary.get("residuals", {})
    rel = r.get("power_residual_relative")
    if rel is not None and rel > 1e-9:
        reasons.append(f"residuals.power_residual_relative is {rel:.3g}, above 1e-9 of the"
                       " largest motor power: the loads are doubtful")
    bad = r.get("sign_inconsistent_samples")
    if bad:
        reasons.append(f"residuals.sign_inconsistent_samples: {bad} of {summary['samples']}"
                       " samples have no sign-consistent solution; their mesh and bearing"
                       " loads are not reliable")
    return ("incomplete" if reasons else "pass"), reasons


def _peak_rows(group: dict, name: str, quantities, units) -> list[list[str]]:
    rows = []
    for q, unit in zip(quantities, units):
        v = group.get(f"{name}.{q}")
        if v is not None:
            rows.append([q, unit, _g(v["peak"]), _g(v["at"]), _g(v["rms"])])
    return rows


def analysis_page(res, summary: dict) -> str:
    """The body of analysis.html for (display-thinned) Results and the summary dict."""
    mech = res.mechanism
    t = res.t
    page = _Page()
    status, reasons = analysis_verdict(summary)
    page.add(f"<h1>Analysis: {esc(summary.get('mechanism', mech.name))}</h1>")
    page.add('<nav><a href="#motors">motors</a><a href="#gears">gear pairs</a>'
             '<a href="#bearings">bearings</a><a href="#view">3-D view</a>'
             '<a href="#inputs">inputs and settings</a></nav>')
    r = summary.get("residuals", {})
    page.add(f'<div class="verdict">Checks: {_badge(status)} — power balance residual'
             f" {_g(r.get('power_residual'), 3)} W ({_g(r.get('power_residual_relative'), 2)} of"
             f" the peak motor power; limit 1e-9), axial moment residual"
             f" {_g(r.get('axial_residual'), 3)} N m. {summary['samples']} samples over"
             f" {_g(summary.get('duration'))} s, {esc(summary.get('method'))} method."
             + ("".join(f"<ul class=\"reasons\"><li>{esc(x)}</li></ul>" for x in reasons))
             + "<p class=\"note\">No sizing here: <code>grmtool report</code> checks motors,"
             " gears and bearings against their limits (pass / fail / incomplete).</p></div>")
    notes = list(summary.get("warnings", []))
    if summary.get("rates_derived"):
        notes.append("velocities and accelerations were derived by a cubic spline of the positions")
    if summary.get("plot_stride"):
        notes.append(f"plots show every {summary['plot_stride']}-th sample (display only)")
    for w in notes:
        page.add(f'<p class="note">note: {esc(w)}</p>')
    cols = ["quantity", "unit", "peak |value|", "at t [s]", "RMS"]
    page.add('<h2 id="motors">Motors</h2>')
    for a in mech.actuator_names:
        j = mech.joint_names[mech.actuator_joint[mech.actuator_names.index(a)]]
        page.add(f'<div class="part info"><h3>motor {esc(a)} on joint {esc(j)}</h3>')
        page.add(_table(cols, _peak_rows(summary.get("actuators", {}), a,
                                         ("torque", "speed", "power"), ("N m", "rad/s", "W"))))
        page.plot(stacked(t, [("torque", "N m", {f"{a} torque": res.motor_torque[a]}),
                              ("speed", "rad/s", {f"{a} speed": res.motor_speed[a]}),
                              ("power", "W", {f"{a} power": res.motor_power[a]})],
                          f"motor {a}: torque, speed and power"))
        page.add("</div>")
    page.add('<h2 id="gears">Gear pairs</h2><p class="note">Force of k\'s gear on j\'s gear in'
             ' the mesh frame: tangential (y), radial (x, towards j\'s centre when negative),'
             ' axial (z, along j\'s axis).</p>')
    gs = mech.gears
    if not gs.count:
        page.add("<p>(no gear pairs)</p>")
    for u, g in enumerate(gs.names):
        page.add(f'<div class="part info"><h3>gear pair {esc(g)}: {esc(gs.kind[u])},'
                 f" {gs.teeth[u, 0]}:{gs.teeth[u, 1]} teeth, {esc(mech.link_names[gs.link_j[u]])}"
                 f" → {esc(mech.link_names[gs.link_k[u]])}, e_jk {gs.ratio[u]:+.4g}</h3>")
        page.add(_table(cols, _peak_rows(summary.get("gears", {}), g,
                                         ("tangential", "radial", "axial"), ("N",) * 3)))
        page.plot(stacked(t, [("tangential", "N", {f"{g} tangential": res.tangential[g]}),
                              ("radial", "N", {f"{g} radial": res.radial[g]}),
                              ("axial", "N", {f"{g} axial": res.axial[g]})],
                          f"gear pair {g}: mesh forces"))
        page.add("</div>")
    page.add('<h2 id="bearings">Bearings</h2><p class="note">Reaction of the parent on the'
             " child in the joint frame, moment about the bearing centre.</p>")
    for j in mech.joint_names:
        b = res.bearing[j]
        page.add(f'<div class="part info"><h3>bearing of joint {esc(j)}</h3>')
        page.add(_table(cols, _peak_rows(summary.get("bearings", {}), j,
                                         ("radial", "axial", "tilt"), ("N", "N", "N m"))))
        page.plot(stacked(t, [("radial", "N", {f"{j} radial": b["radial"]}),
                              ("axial", "N", {f"{j} axial": b["axial"]}),
                              ("tilt", "N m", {f"{j} tilt": b["tilt"]})],
                          f"bearing {j}: radial, axial force and tilting moment"))
        page.add("</div>")
    _view_section(page, res)
    page.add('<h2 id="inputs">Inputs and settings</h2>')
    rows = [[k, str(v)] for k, v in (summary.get("inputs") or {}).items()]
    rows += [["method", summary.get("method")], ["samples", summary.get("samples")],
             ["duration [s]", _g(summary.get("duration"))], ["table format", summary.get("format")],
             ["rates derived by spline", summary.get("rates_derived")]]
    page.add(_table(["input", "value"], rows))
    return page.html()


def write_analysis_html(res, summary: dict, folder: Path) -> str:
    """Write analysis.html into ``folder``; returns its name."""
    body = analysis_page(res, summary)
    write_page(Path(folder) / "analysis.html", f"analysis: {summary.get('mechanism', '')}", body)
    return "analysis.html"


# ------------------------------------------------------------------ report.html
