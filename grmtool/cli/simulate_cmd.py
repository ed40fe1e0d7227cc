"""``grmtool simulate``: forward dynamics from motor torques, or tracking a trajectory."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import AngleUnit, _console, _user_errors


def _numbers(text: str | None, key: str) -> list[float] | float | None:
    from ..errors import TrajectoryError
    if text is None:
        return None
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise TrajectoryError(f"expected a number or comma-separated numbers, got {text!r}",
                              key=key) from None
    return vals[0] if len(vals) == 1 else vals


def _angles(text: str | None, n: int, names, unit: AngleUnit, key: str):
    import numpy as np
    from ..errors import TrajectoryError
    if text is None:
        return None
    vals = _numbers(text, key)
    vals = [vals] if isinstance(vals, float) else vals
    if len(vals) != n or not all(np.isfinite(vals)):
        raise TrajectoryError(f"expected {n} finite numbers (for {', '.join(names)}), got "
                              f"{text!r}", key=key)
    arr = np.array(vals, dtype=float)
    return np.deg2rad(arr) if unit == AngleUnit.deg else arr


def _progress_bar():
    """A callback(fraction) drawing a transient progress bar on a terminal, else None."""
    if not sys.stderr.isatty():
        return None, None
    from rich.progress import Progress
    bar = Progress(console=_console(stderr=True), transient=True)
    task = bar.add_task("simulating", total=1.0)
    return bar, (lambda f: bar.update(task, completed=f))


def simulate(
    mechanism: Annotated[Path, typer.Argument(help="Mechanism file (YAML).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (written whole or not at all).")],
    torques: Annotated[Optional[Path], typer.Option("--torques", help="Motor torques: CSV with columns t, <actuator>... (s, N m).")] = None,
    track: Annotated[Optional[Path], typer.Option("--track", help="Trajectory file to track with the computed-torque controller inside the motor limits.")] = None,
    kp: Annotated[str, typer.Option("--kp", help="Position gain, 1/s² (one number, or one per primary joint).")] = "400",
    kd: Annotated[str, typer.Option("--kd", help="Rate gain, 1/s (one number, or one per primary joint).")] = "40",
    no_limits: Annotated[bool, typer.Option("--no-limits", help="Track without the motors' peak torque and speed limits.")] = False,
    start: Annotated[Optional[str], typer.Option(help="Start angles, one per primary joint (default: zero, or the tracked trajectory's start).")] = None,
    start_rates: Annotated[Optional[str], typer.Option("--start-rates", help="Start rates, one per primary joint (per s).")] = None,
    angle_unit: Annotated[AngleUnit, typer.Option(help="Unit of --start, --start-rates and the tracked trajectory's angles.")] = AngleUnit.rad,
    method: Annotated[str, typer.Option(help="solve_ivp method: RK45, DOP853, Radau, BDF or LSODA.")] = "RK45",
    rtol: Annotated[float, typer.Option(help="Relative tolerance of the integrator.")] = 1e-8,
    atol: Annotated[float, typer.Option(help="Absolute tolerance of the integrator (rad, rad/s).")] = 1e-9,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing result folder.")] = False,
):
    """Integrate the motion (forward dynamics, exact geared mass matrix) from motor
    torques, or track a trajectory; writes trajectory.csv (the trajectory format, for
    analyze and report), motors.csv and summary.json."""
    import numpy as np
    from .. import load_mechanism
    from ..errors import TrajectoryError
    from ..output.tables import check_target
    from ..dynamics.simulate import read_torque_csv, simulate_torques, simulate_tracking
    from ..output.simulation import write_simulation
    if (torques is None) == (track is None):
        raise TrajectoryError("give exactly one of --torques (motor torques to integrate) and"
                              " --track (a trajectory to follow)", key="--torques")
    check_target(out, force=force)
    mech = load_mechanism(mechanism)
    n, names = mech.n_primary, mech.primary_joint_names
    theta0 = _angles(start, n, names, angle_unit, "--start")
    theta_d0 = _angles(start_rates, n, names, angle_unit, "--start-rates")
    bar, progress = _progress_bar()
    try:
        if bar is not None:
            bar.start()
        if torques is not None:
            t, xi = read_torque_csv(torques, mech.actuator_names)
            sim = simulate_torques(mech, t, xi, theta0, theta_d0, method=method, rtol=rtol,
                                   atol=atol, progress=progress)
        else:
            from ..trajectory.stream import iter_trajectory
            from ..trajectory import trajectory_from_arrays
            parts = list(iter_trajectory(track, names, angle_unit=angle_unit.value))
            ref = parts[0] if len(parts) == 1 else trajectory_from_arrays(
                np.concatenate([p.t for p in parts]),
                np.concatenate([p.theta for p in parts]),
                np.concatenate([p.theta_d for p in parts]),
                np.concatenate([p.theta_dd for p in parts]), source=str(track))
            sim = simulate_tracking(mech, ref, kp=_numbers(kp, "--kp"), kd=_numbers(kd, "--kd"),
                                    theta0=theta0, theta_d0=theta_d0, limits=not no_limits,
                                    method=method, rtol=rtol, atol=atol, progress=progress)
    finally:
        if bar is not None:
            bar.stop()
    write_simulation(mech, sim, out, force=force)
    con = _console()
    info = sim.info
    con.print(f"{sim.trajectory.n_samples} samples, {sim.trajectory.duration:g} s simulated "
              f"({info['method']}, rtol {info['rtol']:g}, atol {info['atol']:g}, "
              f"{info['function_evaluations']} evaluations)", markup=False)
    what = "cut by" if sim.commanded is not None else "beyond"
    for a, name in enumerate(mech.actuator_names):
        nt, ns = int(sim.torque_limited[:, a].sum()), int(sim.speed_limited[:, a].sum())
        if nt or ns:
            t = sim.trajectory.t
            first = t[np.argmax(sim.torque_limited[:, a] | sim.speed_limited[:, a])]
            con.print(f"{name}: {nt} samples {what} the torque limit, {ns} {what} the speed "
                      f"limit (first at t = {first:g} s)", markup=False)
    if sim.error is not None:
        for j, name in enumerate(names):
            e = abs(sim.error[:, j])
            con.print(f"{name}: tracking error max {e.max():.3g} rad, rms "
                      f"{(e ** 2).mean() ** 0.5:.3g} rad", markup=False)
    con.print(f"results written to {out}/", markup=False)


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to ``app``."""
    app.command("simulate")(_user_errors(simulate))
