"""``grmtool view``: one call into :mod:`grmtool.view` (:func:`run_view` returns the lines
to print)."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import AngleUnit, Space, _console, _user_errors


def view(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    trajectory: Annotated[Optional[Path], typer.Argument(help="Trajectory file (CSV or Parquet): a time slider moves the mechanism.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="HTML page to write (self-contained, works offline).")] = None,
    png: Annotated[Optional[Path], typer.Option("--png", help="Draw the home pose to this PNG file.")] = None,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angle columns of the trajectory.")] = AngleUnit.rad,
    space: Annotated[Space, typer.Option(help="Columns are primary joints, or actuators (Θ = A⁻ᵀ Q).")] = Space.joints,
    frames: Annotated[int, typer.Option("--frames", min=2, max=1000, help="Poses shown on the slider (display only).")] = 120,
):
    """Show the mechanism in 3-D from its own kinematics: links, joint axes, gears at their
    pitch radii, pitch points, motors; with a trajectory, a time slider and play button."""
    for line in run_view(mechanism, trajectory, out, png, angle_unit.value, space.value, frames):
        _console().print(line, markup=False, soft_wrap=True)


def run_view(mechanism: Path, trajectory: Path | None, out: Path | None, png: Path | None,
             angle_unit: str, space: str, frames: int) -> list[str]:
    from .. import load_mechanism
    from ..errors import GrmError
    from ..view import read_poses, write_view, write_view_png
    if out is None and png is None:
        raise GrmError("nothing to draw to: give --out VIEW.html and/or --png VIEW.png",
                       key="--out")
    if out is not None and Path(out).suffix.lower() not in (".html", ".htm"):
        raise GrmError(f"'{out}' does not end in .html; the view is an HTML page", key="--out")
    if png is not None and Path(png).suffix.lower() != ".png":
        raise GrmError(f"'{png}' does not end in .png", key="--png")
    mech = load_mechanism(mechanism)
    lines = [f"warning: {w}" for w in mech.warnings]
    if out is not None:
        t = theta = None
        if trajectory is not None:
            t, theta = read_poses(mech, trajectory, angle_unit, space)
        write_view(mech, out, t, theta, frames)
        lines.append(f"3-D view written to {out}"
                     + (f" ({min(frames, theta.shape[0])} of {theta.shape[0]} poses on the slider)"
                        if theta is not None else " (home pose)"))
    elif trajectory is not None:
        lines.append("note: the trajectory only moves the HTML view (--out); --png draws the"
                     " home pose")
    if png is not None:
        write_view_png(mech, png)
        lines.append(f"home pose drawn to {png}")
    return lines


def register(app: typer.Typer) -> None:
    """Add the ``view`` command to ``app``."""
    app.command()(_user_errors(view))
