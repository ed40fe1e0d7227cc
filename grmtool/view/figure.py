"""The interactive 3-D view as a plotly figure dict (built as plain JSON-ready data, arrays
as base64 float32 typed arrays, so that pages stay small). plotly itself is imported only
where a page is written (:mod:`grmtool.view.page`)."""
from __future__ import annotations

import base64

import numpy as np

from ..model.mechanism import Mechanism
from .scene import RIM_POINTS, Scene

ROLE_COLOUR = {"base": "#6b6b6b", "primary": "#1f5fa8", "secondary": "#d9822b"}
PAIR_COLOURS = ["#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f",
                "#ff7f0e", "#1f77b4", "#d62728"]
MOTOR_COLOUR = "#c2185b"
CONTACT_COLOUR = "#d62728"
FRAME_COLOURS = ("#e41a1c", "#4daf4a", "#377eb8")      # x, y, z


def typed(a) -> dict:
    """A numeric array as plotly's typed-array spec (float32, base64; NaN stays a gap)."""
    a = np.ascontiguousarray(np.asarray(a, dtype="<f4").ravel())
    return {"dtype": "f4", "bdata": base64.b64encode(a.tobytes()).decode("ascii")}


def _xyz(points: np.ndarray) -> dict:
    """(k, 3) points -> {"x", "y", "z"} typed arrays."""
    return {"x": typed(points[:, 0]), "y": typed(points[:, 1]), "z": typed(points[:, 2])}


def _segments(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """(k, 3) starts and ends -> (3k, 3) polyline with NaN gaps."""
    k = starts.shape[0]
    out = np.full((3 * k, 3), np.nan)
    out[0::3], out[1::3] = starts, ends
    return out


def _fmt_mm(x: float) -> str:
    return f"{x * 1e3:.4g} mm"


class _Builder:
    """Traces of the home (first) pose and, for every pose, the moving parts' coordinates."""

    def __init__(self, mech: Mechanism, scene: Scene):
        self.mech, self.scene = mech, scene
        self.traces: list[dict] = []
        self.movers: list[tuple[int, callable]] = []      # (trace index, pose -> data update)
        self.frame_traces: list[int] = []

    def add(self, trace: dict, update=None) -> int:
        self.traces.append(trace)
        k = len(self.traces) - 1
        if update is not None:
            self.movers.append((k, update))
        return k

    # ------------------------------------------------------------------ parts
    def links(self):
        m, s = self.mech, self.scene
        role = m.topology.role
        for i, name in enumerate(m.link_names):
            path = s.link_paths[i]
            if path.shape[1] == 0:
                continue
            text = (f"link {name} ({role[i]})<br>mass {m.mass[i]:.4g} kg"
                    + (f"<br>joint {m.joint_names[i - 1]}" if i > 0 else ""))
            upd = (lambda p, i=i: _xyz(s.link_paths[i][p]))
            self.add({"type": "scatter3d", "mode": "lines", "name": f"link {name}",
                      "legendgroup": "links", "legendgrouptitle": {"text": "links"},
                      "line": {"color": ROLE_COLOUR[role[i]], "width": 8 if i <= m.n_primary else 6},
                      "hovertext": text, "hoverinfo": "text", **upd(0)}, upd)

    def axes(self):
        m, s = self.mech, self.scene
        L = 0.18 * s.size
        labels = m.topology.axis_label
        act = {int(j): a for a, j in zip(m.actuator_names, m.actuator_joint)}

        def seg(p):
            d, c = s.axis_dir[p], s.axis_point[p]
            return _segments(c - 0.5 * L * d, c + 0.5 * L * d)

        texts = []
        for j, name in enumerate(m.joint_names):
            kind = "primary" if j < m.n_primary else "secondary"
            texts += [f"joint {name} ({kind}), axis {labels[j]}"
                      + (f", motor {act[j]}" if j in act else "")] * 3
        self.add({"type": "scatter3d", "mode": "lines", "name": "joint axes",
                  "legendgroup": "axes", "line": {"color": "black", "width": 4, "dash": "dash"},
                  "hovertext": texts, "hoverinfo": "text", **_xyz(seg(0))},
                 lambda p: _xyz(seg(p)))

        def heads(p):                 # the +z end of each axis, drawn solid and thick
            tip = s.axis_point[p] + 0.5 * L * s.axis_dir[p]
            return _xyz(_segments(tip - 0.22 * L * s.axis_dir[p], tip))

        self.add({"type": "scatter3d", "mode": "lines", "name": "joint axes (+z end)",
                  "legendgroup": "axes", "showlegend": False,
                  "line": {"color": "black", "width": 9},
                  "hovertext": [f"joint {n}: +z end of its axis" for n in m.joint_names for _ in range(3)],
                  "hoverinfo": "text", **heads(0)}, heads)

    def gears(self):
        m, s = self.mech, self.scene
        gs = m.gears
        n = RIM_POINTS
        for g, rim, inner, mark in zip(s.gears, s.gear_rim, s.gear_inner, s.gear_mark):
            u = g.pair
            colour = PAIR_COLOURS[u % len(PAIR_COLOURS)]
            pname = gs.names[u]
            kind = gs.kind[u]
            what = ("bevel" if kind == "bevel" else "ring (internal)" if g.ring
                    else "spur" + (" pinion of an internal pair" if kind == "internal" else ""))
            text = (f"gear pair {pname}, {'j' if g.side == 0 else 'k'} gear on {m.link_names[g.link]}"
                    f"<br>{what}, {g.teeth} teeth, pitch radius {_fmt_mm(g.radius)}"
                    + (f", cone {np.rad2deg(g.cone):.4g}°" if kind == "bevel" else "")
                    + f"<br>e_jk = {gs.ratio[u]:+.4g}, carrier {m.link_names[gs.carrier[u]]}")
            centre = s.gear_centre[s.gears.index(g)]
            if inner is None:                    # a disc: fan about the centre
                ii = np.zeros(n, dtype=int)
                jj = np.arange(1, n + 1)
                kk = np.r_[np.arange(2, n + 1), 1]

                def verts(p, rim=rim, centre=centre):
                    return _xyz(np.vstack([centre[p], rim[p, :n]]))
            else:                                # a frustum of the pitch cone
                a = np.arange(n)
                b1 = (a + 1) % n
                ii = np.r_[a, b1]
                jj = np.r_[b1, n + b1]
                kk = np.r_[n + a, n + a]

                def verts(p, rim=rim, inner=inner):
                    return _xyz(np.vstack([rim[p, :n], inner[p, :n]]))
            self.add({"type": "mesh3d",
                      "name": f"{pname} {gs.teeth[u, 0]}:{gs.teeth[u, 1]} {'ring' if kind == 'internal' else kind}",
                      "legendgroup": f"gear {pname}", "legendgrouptitle": {"text": f"gear pair {pname}"},
                      "showlegend": g.side == 0, "color": colour,
                      "opacity": 0.45 if g.ring else 0.6, "flatshading": True,
                      "i": ii.tolist(), "j": jj.tolist(), "k": kk.tolist(),
                      "hovertext": text, "hoverinfo": "text", **verts(0)}, verts)

            def outline(p, rim=rim, mark=mark):
                return _xyz(np.vstack([rim[p], np.full((1, 3), np.nan), mark[p]]))
            self.add({"type": "scatter3d", "mode": "lines", "name": f"{pname} pitch circle",
                      "legendgroup": f"gear {pname}", "showlegend": False,
                      "line": {"color": colour, "width": 4},
                      "hovertext": text, "hoverinfo": "text", **outline(0)}, outline)

    def contacts(self):
        m, s = self.mech, self.scene
        gs = m.gears
        if not gs.count:
            return
        texts = [f"pitch point of {name} ({gs.kind[u]})<br>teeth {gs.teeth[u, 0]}:{gs.teeth[u, 1]},"
                 f" e_jk {gs.ratio[u]:+.4g}, pressure angle"
                 f" {np.rad2deg(np.arctan(gs.tan_pressure[u])):.3g}°<br>in {m.link_names[gs.carrier[u]]}:"
                 f" [{', '.join(f'{x:.4g}' for x in gs.contact_in_carrier[u])}] m"
                 for u, name in enumerate(gs.names)]
        self.add({"type": "scatter3d", "mode": "markers+text", "name": "contact points",
                  "marker": {"color": CONTACT_COLOUR, "size": 5, "symbol": "diamond"},
                  "text": list(gs.names), "textposition": "top center",
                  "textfont": {"color": CONTACT_COLOUR, "size": 11},
                  "hovertext": texts, "hoverinfo": "text", **_xyz(s.contact[0])},
                 lambda p: _xyz(s.contact[p]))

    def motors(self):
        m, s = self.mech, self.scene
        if not m.n_actuators:
            return
        j = np.asarray(m.actuator_joint, dtype=int)
        texts = [f"motor {a} on joint {m.joint_names[jj]} (drives {m.link_names[jj + 1]}"
                 f" relative to {m.link_names[m.parent[jj + 1]]})"
                 for a, jj in zip(m.actuator_names, j)]
        self.add({"type": "scatter3d", "mode": "markers+text", "name": "motors",
                  "marker": {"color": MOTOR_COLOUR, "size": 9, "symbol": "square",
                             "line": {"color": "white", "width": 1}},
                  "text": [f"{a}" for a in m.actuator_names], "textposition": "middle right",
                  "textfont": {"color": MOTOR_COLOUR, "size": 13},
                  "hovertext": texts, "hoverinfo": "text", **_xyz(s.axis_point[0][j])},
                 lambda p: _xyz(s.axis_point[p][j]))

    def labels(self):
        m, s = self.mech, self.scene

        def where(p):
            pts = []
            for i in range(m.n_links):
                path = s.link_paths[i][p]
                ok = path[np.isfinite(path[:, 0])]
                pts.append(ok.mean(axis=0) if len(ok) else s.origin[p, i])
            return np.array(pts)
        self.add({"type": "scatter3d", "mode": "text", "name": "link names",
                  "text": list(m.link_names), "textfont": {"size": 11, "color": "#333"},
                  "hoverinfo": "skip", **_xyz(where(0))}, lambda p: _xyz(where(p)))

    def frames(self):
        m, s = self.mech, self.scene
        L = 0.08 * s.size
        for c, name in enumerate("xyz"):
            def seg(p, c=c):
                return _xyz(_segments(s.origin[p], s.origin[p] + L * s.rot[p, :, :, c]))
            texts = []
            for i, ln in enumerate(m.link_names):
                texts += [f"frame of {ln}: {name} axis"] * 3
            k = self.add({"type": "scatter3d", "mode": "lines", "name": f"frames {name}",
                          "legendgroup": "frames", "visible": False,
                          "line": {"color": FRAME_COLOURS[c], "width": 4},
                          "hovertext": texts, "hoverinfo": "text", **seg(0)}, seg)
            self.frame_traces.append(k)


def _extent(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner of every drawn point over all poses, with a margin; at
    least a tenth of the largest span in each direction (a planar mechanism is not flat)."""
    pts = [p.reshape(-1, 3) for p in scene.link_paths] + [r.reshape(-1, 3) for r in scene.gear_rim]
    pts.append(scene.origin.reshape(-1, 3))
    pts.append((scene.axis_point + 0.09 * scene.size * scene.axis_dir).reshape(-1, 3))
    pts.append((scene.axis_point - 0.09 * scene.size * scene.axis_dir).reshape(-1, 3))
    allp = np.concatenate(pts)
    allp = allp[np.isfinite(allp[:, 0])]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    half = np.maximum(half, 0.1 * half.max()) * 1.08 + 1e-9
    return mid - half, mid + half


def view_figure(mech: Mechanism, scene: Scene, title: str | None = None,
                height: int = 640) -> dict:
    """The 3-D view as a plotly figure dict: the first pose, and with several poses one
    animation frame each, a time slider and a play button; a button shows the link frames."""
    b = _Builder(mech, scene)
    b.links()
    b.axes()
    b.gears()
    b.contacts()
    b.motors()
    b.labels()
    b.frames()
    P = scene.theta.shape[0]
    axis = {"showbackground": True, "backgroundcolor": "#f4f6fa", "gridcolor": "#d0d4dc",
            "zerolinecolor": "#9aa0aa"}
    lo, hi = _extent(scene)
    span = hi - lo
    ranges = [[float(lo[c]), float(hi[c])] for c in range(3)]
    ratio = span / span.max()
    layout = {
        "height": height, "margin": {"l": 0, "r": 0, "t": 30, "b": 0},
        "paper_bgcolor": "white",
        # fixed ranges over every pose (the picture does not rescale as it moves), equal
        # scale on the three axes
        "scene": {"aspectmode": "manual",
                  "aspectratio": {"x": float(ratio[0]), "y": float(ratio[1]), "z": float(ratio[2])},
                  "xaxis": {**axis, "title": {"text": "x0 [m]"}, "range": ranges[0]},
                  "yaxis": {**axis, "title": {"text": "y0 [m]"}, "range": ranges[1]},
                  "zaxis": {**axis, "title": {"text": "z0 [m]"}, "range": ranges[2]},
                  "camera": {"eye": {"x": 1.2, "y": -1.2, "z": 0.7}}},
        "legend": {"groupclick": "togglegroup", "font": {"size": 11}, "itemsizing": "constant"},
        "hoverlabel": {"align": "left"},
    }
    menus = [{"type": "buttons", "direction": "right", "x": 0.0, "y": 1.0, "xanchor": "left",
              "yanchor": "bottom", "pad": {"t": 0, "r": 6}, "showactive": False,
              "buttons": [{"label": "show link frames", "method": "restyle",
                           "args": [{"visible": True}, b.frame_traces]},
                          {"label": "hide link frames", "method": "restyle",
                           "args": [{"visible": False}, b.frame_traces]}]}]
    if title:
        layout["title"] = {"text": title, "x": 0.5}
    fig: dict = {"data": b.traces, "layout": layout}
    if P > 1:
        t = scene.t if scene.t is not None else np.arange(P, dtype=float)
        movers = b.movers
        frames = []
        for p in range(P):
            frames.append({"name": f"f{p}", "traces": [k for k, _ in movers],
                           "data": [fn(p) for _, fn in movers]})
        fig["frames"] = frames
        anim = {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
                "transition": {"duration": 0}}
        menus.append({"type": "buttons", "direction": "right", "x": 0.0, "y": 0.0,
                      "xanchor": "left", "yanchor": "top", "pad": {"t": 40, "r": 10},
                      "showactive": False,
                      "buttons": [{"label": "▶ play", "method": "animate",
                                   "args": [None, {**anim, "frame": {"duration": 60, "redraw": True},
                                                   "fromcurrent": True}]},
                                  {"label": "❚❚ pause", "method": "animate",
                                   "args": [[None], anim]}]})
        layout["sliders"] = [{
            "active": 0, "x": 0.16, "len": 0.82, "y": 0.0, "yanchor": "top",
            "pad": {"t": 30, "b": 10},
            "currentvalue": {"prefix": "t = ", "suffix": " s", "visible": True},
            "steps": [{"label": f"{t[p]:.3g}", "method": "animate",
                       "args": [[f"f{p}"], anim]} for p in range(P)]}]
        layout["margin"]["b"] = 90
        layout["height"] = height + 60
    layout["updatemenus"] = menus
    return fig
