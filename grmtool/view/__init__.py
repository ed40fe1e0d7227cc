"""Seeing a mechanism: the 3-D view (:func:`view_figure`), its page (:func:`write_view`),
a static picture of the home pose (:func:`write_view_png`) and the HTML pages of
``analyze`` and ``report`` (:mod:`grmtool.view.reports`, :mod:`grmtool.view.report_page`).

plotly is imported only when a page is written; matplotlib only when a PNG is drawn.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ..errors import OutputError
from ..model.mechanism import Mechanism
from .scene import Scene, build_scene, display_indices

__all__ = ["build_scene", "display_indices", "view_scene", "write_view", "write_view_png",
           "read_poses"]

VIEW_FRAMES = 120


def view_scene(mech: Mechanism, t: np.ndarray | None = None, theta: np.ndarray | None = None,
               frames: int = VIEW_FRAMES) -> Scene:
    """The scene of the home pose (theta None), or of at most ``frames`` poses spread over
    the trajectory (t (N,), theta (N, n) rad)."""
    if theta is None:
        return build_scene(mech, np.zeros((1, mech.n_primary)))
    theta = np.atleast_2d(theta)
    idx = display_indices(theta.shape[0], frames)
    return build_scene(mech, theta[idx], None if t is None else np.asarray(t)[idx])


def read_poses(mech: Mechanism, path: Path, angle_unit: str = "rad",
               space: str = "joints") -> tuple[np.ndarray, np.ndarray]:
    """t (N,) and primary joint angles (N, n) rad of a trajectory file (CSV or Parquet)."""
    from ..trajectory.stream import iter_trajectory
    ts, thetas = [], []
    for chunk in iter_trajectory(path, mech.primary_joint_names, angle_unit=angle_unit,
                                 space=space, actuator_names=mech.actuator_names,
                                 structure_matrix=mech.A):
        ts.append(chunk.t)
        thetas.append(chunk.theta)
    return np.concatenate(ts), np.concatenate(thetas)


def _atomic_write(path: Path, write) -> Path:
    """``write(tmp_path)`` beside ``path``, then rename: nothing half written."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError("its folder does not exist; create it or choose another path",
                          file=str(path))
    if path.is_dir():
        raise OutputError("is a folder; give a file name", file=str(path))
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.partial-", dir=parent, suffix=path.suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"cannot write the file ({exc.strerror or exc})", file=str(path)) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def view_body(mech: Mechanism, scene: Scene, div_id: str = "view3d") -> str:
    """The HTML of the 3-D view (figure and a one-line legend of what is drawn)."""
    from .figure import view_figure
    from .page import figure_div
    note = ("<p class=\"note\">Links are drawn through their joint frames (blue: primary,"
            " orange: secondary, grey: base); dashed black lines are the joint axes,"
            " solid at their +z end; each gear is its pitch disc (spur, ring) or pitch-cone"
            " face (bevel) at its pitch radius, with a spoke that turns with it; red diamonds are the pitch points,"
            " magenta squares the motors. Hover for names and values; drag to turn, scroll to"
            " zoom; the legend hides parts; <i>show link frames</i> draws every link's"
            " frame (x red, y green, z blue).</p>")
    return figure_div(view_figure(mech, scene), div_id) + note


def write_view(mech: Mechanism, out: Path, t: np.ndarray | None = None,
               theta: np.ndarray | None = None, frames: int = VIEW_FRAMES) -> Path:
    """Write the self-contained 3-D view page of ``mech`` (home pose, or the trajectory
    ``t``/``theta`` with a time slider)."""
    from .page import esc, write_page
    scene = view_scene(mech, t, theta, frames)
    head = f"<h1>{esc(mech.name)}</h1><p>{esc(mech.description or '')}</p>"
    if theta is not None:
        head += (f"<p class=\"note\">{np.atleast_2d(theta).shape[0]} samples;"
                 f" {scene.theta.shape[0]} poses shown (thinned for display only).</p>")
    body = head + view_body(mech, scene)
    return _atomic_write(out, lambda p: write_page(p, f"{mech.name}: 3-D view", body))


def write_view_png(mech: Mechanism, out: Path) -> Path:
    """The home pose as a static picture (matplotlib 3-D; no browser needed)."""
    from .png import draw_scene
    scene = view_scene(mech)

    def write(p: Path):
        from .plots import _pyplot
        fig = draw_scene(mech, scene)
        fig.savefig(p, dpi=110, format="png")
        _pyplot().close(fig)
    return _atomic_write(out, write)
