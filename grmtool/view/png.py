"""The home pose as a static matplotlib 3-D picture (for docs and tests; no browser)."""
from __future__ import annotations

import numpy as np

from ..model.mechanism import Mechanism
from .figure import CONTACT_COLOUR, MOTOR_COLOUR, PAIR_COLOURS, ROLE_COLOUR
from .scene import RIM_POINTS, Scene


def draw_scene(mech: Mechanism, scene: Scene, pose: int = 0):
    """A figure of one pose: links, joint axes, gears (pitch discs and cone faces), pitch
    points, motors, with a legend."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from .plots import _pyplot
    plt = _pyplot()
    fig = plt.figure(figsize=(8, 6.4))
    ax = fig.add_subplot(111, projection="3d")
    role = mech.topology.role
    s, p = scene, pose
    for i, name in enumerate(mech.link_names):
        path = s.link_paths[i][p]
        if path.shape[0] == 0:
            continue
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color=ROLE_COLOUR[role[i]],
                lw=3.5 if i <= mech.n_primary else 2.5, solid_capstyle="round")
        ok = path[np.isfinite(path[:, 0])]
        c = ok.mean(axis=0)
        ax.text(c[0], c[1], c[2], f" {name}", fontsize=8, color="#222")
    L = 0.18 * s.size
    for j, name in enumerate(mech.joint_names):
        d, c = s.axis_dir[p, j], s.axis_point[p, j]
        a, b = c - 0.5 * L * d, c + 0.5 * L * d
        ax.plot(*zip(a, b), color="black", lw=1, ls="--")
        ax.quiver(*(b - 0.15 * L * d), *(0.15 * L * d), color="black", lw=1,
                  arrow_length_ratio=0.9)
    n = RIM_POINTS
    for g, rim, inner, centre, mark in zip(s.gears, s.gear_rim, s.gear_inner, s.gear_centre,
                                           s.gear_mark):
        colour = PAIR_COLOURS[g.pair % len(PAIR_COLOURS)]
        r = rim[p, :n]
        if inner is None:
            polys = [r]
        else:
            q = inner[p, :n]
            polys = [[r[k], r[(k + 1) % n], q[(k + 1) % n], q[k]] for k in range(n)]
        ax.add_collection3d(Poly3DCollection(polys, facecolor=colour, alpha=0.35 if g.ring else 0.5,
                                             edgecolor="none"))
        ax.plot(rim[p, :, 0], rim[p, :, 1], rim[p, :, 2], color=colour, lw=1.2)
        ax.plot(mark[p, :, 0], mark[p, :, 1], mark[p, :, 2], color=colour, lw=1)
    gs = mech.gears
    for u, name in enumerate(gs.names):
        c = s.contact[p, u]
        ax.scatter(*c, color=CONTACT_COLOUR, marker="D", s=18, depthshade=False)
        ax.text(c[0], c[1], c[2], f"  {name} {gs.teeth[u, 0]}:{gs.teeth[u, 1]}", fontsize=7,
                color=PAIR_COLOURS[u % len(PAIR_COLOURS)])
    for a, j in zip(mech.actuator_names, mech.actuator_joint):
        c = s.axis_point[p, j]
        ax.scatter(*c, color=MOTOR_COLOUR, marker="s", s=40, depthshade=False)
        ax.text(c[0], c[1], c[2], f"  {a}", fontsize=9, color=MOTOR_COLOUR, weight="bold")
    pts = np.concatenate([np.concatenate([x[p][np.isfinite(x[p][:, 0])] for x in s.link_paths if x.shape[1]])]
                         + [r[p] for r in s.gear_rim])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-6) * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x0 [m]")
    ax.set_ylabel("y0 [m]")
    ax.set_zlabel("z0 [m]")
    ax.view_init(elev=22, azim=-55)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], color=ROLE_COLOUR["primary"], lw=3.5, label="primary link"),
               Line2D([], [], color=ROLE_COLOUR["secondary"], lw=2.5, label="secondary link"),
               Line2D([], [], color=ROLE_COLOUR["base"], lw=3.5, label="base"),
               Line2D([], [], color="black", ls="--", lw=1, label="joint axis (+z arrow)"),
               Line2D([], [], color=CONTACT_COLOUR, marker="D", ls="", label="pitch point"),
               Line2D([], [], color=MOTOR_COLOUR, marker="s", ls="", label="motor")]
    handles += [Line2D([], [], color=PAIR_COLOURS[u % len(PAIR_COLOURS)], lw=6, alpha=0.5,
                       label=f"gear pair {name} ({gs.kind[u]})") for u, name in enumerate(gs.names)]
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)
    ax.set_title(f"{mech.name}: home pose (all primary joint angles 0)", fontsize=10)
    fig.tight_layout()
    return fig
