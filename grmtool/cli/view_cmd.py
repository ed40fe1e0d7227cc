"""``grmtool view``: one call into :mod:`grmtool.view`; returns the lines to print."""
from __future__ import annotations

from pathlib import Path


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
