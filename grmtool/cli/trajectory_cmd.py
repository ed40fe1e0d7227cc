"""``grmtool trajectory``: write a smooth trajectory (one move, waypoints, a motion file)."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import AngleUnit, Profile, _console, _user_errors


def trajectory_cmd(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML); names the joints.")],
    out: Annotated[Path, typer.Option("--out", help="Trajectory file to write: CSV, or Parquet by its .parquet ending.")],
    end: Annotated[Optional[str], typer.Option(help="End angles, one per primary joint, comma separated (the last waypoint).")] = None,
    start: Annotated[Optional[str], typer.Option(help="Start angles (default all 0).")] = None,
    via: Annotated[Optional[list[str]], typer.Option("--via", help="A waypoint (angles, comma separated); repeat for several, in order, before --end.")] = None,
    motion: Annotated[Optional[Path], typer.Option("--motion", help="Motion file (YAML: waypoints, dwells, limits, return, repeat; docs/formats.md) instead of --start/--via/--end.")] = None,
    duration: Annotated[Optional[float], typer.Option(help="Duration of each move, in s (default 2 s, or the shortest within --max-speed/--max-accel).")] = None,
    dwell: Annotated[float, typer.Option(help="Dwell at each waypoint (also before the return), in s.")] = 0.0,
    return_: Annotated[bool, typer.Option("--return", help="End with a move back to the start.")] = False,
    repeat: Annotated[int, typer.Option(help="Run the whole cycle this many times.")] = 1,
    max_speed: Annotated[Optional[str], typer.Option("--max-speed", help="Joint speed limits (angle unit/s): one value or one per joint.")] = None,
    max_accel: Annotated[Optional[str], typer.Option("--max-accel", help="Joint acceleration limits (angle unit/s²): one value or one per joint.")] = None,
    rate: Annotated[float, typer.Option(help="Sample rate, in Hz.")] = 1000.0,
    profile: Annotated[Profile, typer.Option(help="Point-to-point profile of each move.")] = Profile.quintic,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of the angles and limits.")] = AngleUnit.deg,
):
    """Write a smooth trajectory (with exact rates): one move, or a duty cycle through
    waypoints with dwells, a return to the start and repeats."""
    import numpy as np
    from .. import load_mechanism
    from ..errors import TrajectoryError
    from ..trajectory.cycle import Dwell, Move, duty_cycle
    from ..trajectory.motion import motion_trajectory, read_motion_file, write_trajectory
    mech = load_mechanism(mechanism)
    n = mech.n_primary
    names = mech.primary_joint_names
    scale = np.pi / 180.0 if angle_unit == AngleUnit.deg else 1.0

    def parse(text, key, counts=(None,)):
        try:
            vals = [float(x) for x in text.split(",")] if text is not None else [0.0] * n
        except ValueError:
            raise TrajectoryError(f"expected {n} comma-separated numbers, got {text!r}",
                                  key=key) from None
        if not all(np.isfinite(vals)):
            raise TrajectoryError(f"expected finite numbers, got {text!r}", key=key)
        if len(vals) != n and len(vals) not in counts:
            raise TrajectoryError(f"expected {n} angles (for {', '.join(names)}), got {len(vals)}",
                                  key=key)
        return np.array(vals) * scale

    if motion is not None:
        if end is not None or via or start is not None:
            raise TrajectoryError("give either --motion FILE or --start/--via/--end, not both",
                                  key="--motion")
        traj = motion_trajectory(read_motion_file(motion, names), file=str(motion))
        what = f"duty cycle of {motion.name}"
    else:
        points = [parse(v, "--via") for v in (via or [])]
        if end is not None:
            points.append(parse(end, "--end"))
        if not points:
            raise TrajectoryError("give the end angles (--end), waypoints (--via) or a motion "
                                  "file (--motion)", key="--end")
        limits = {}
        for key, text, arg in (("--max-speed", max_speed, "speed_limit"),
                               ("--max-accel", max_accel, "accel_limit")):
            if text is not None:
                lim = parse(text, key, counts=(1,))
                if np.any(lim <= 0):
                    raise TrajectoryError(f"limits must be > 0, got {text!r}", key=key)
                limits[arg] = lim
        dur = duration if duration is not None else (None if limits else 2.0)
        a = parse(start, "--start")
        segs = []
        for k, p in enumerate(points):
            if k and dwell > 0:
                segs.append(Dwell(dwell))
            segs.append(Move(p, dur, profile.value))
        if dwell < 0:
            raise TrajectoryError(f"expected a dwell >= 0 s, got {dwell:g}", key="--dwell")
        try:
            traj = duty_cycle(a, segs, return_to_start=return_, return_duration=dur,
                              dwell_before_return=dwell, repeat=repeat, rate_hz=rate,
                              return_profile=profile.value, joint_names=names,
                              unit=angle_unit.value, **limits)
        except TrajectoryError as exc:      # name the option, not the API argument
            option = {"t_total": "--duration", "rate_hz": "--rate", "duration": "--duration",
                      "repeat": "--repeat", "dwell": "--dwell"}.get(exc.key)
            if option is None:
                raise
            raise TrajectoryError(exc.message.replace(exc.key, option), key=option) from None
        single = len(points) == 1 and not return_ and repeat == 1
        what = (f"{profile.value}, {traj.duration:g} s" if single else
                f"duty cycle of {len(segs) + bool(return_) * (1 + (dwell > 0))} segments"
                f" x {repeat}, {traj.duration:g} s")
    write_trajectory(traj, out, names)
    _console().print(f"{traj.t.shape[0]} samples ({what}) written to {out}", markup=False)


def register(app: typer.Typer) -> None:
    """Add the ``trajectory`` command to ``app``."""
    app.command("trajectory")(_user_errors(trajectory_cmd))
