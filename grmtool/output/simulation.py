"""The folder of ``grmtool simulate``: DIR/trajectory.csv, DIR/motors.csv,
DIR/commanded.csv (tracking) and DIR/summary.json of a :class:`~grmtool.dynamics.simulate.Simulation`
(its limits cut or exceeded, as time intervals), staged and moved into place whole. The
motion itself is computed by :mod:`grmtool.dynamics.simulate` (the dynamics layer, which writes
nothing).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..model.mechanism import Mechanism
from .tables import staged_folder
from ..trajectory import write_trajectory_csv


def write_torque_csv(path, t: np.ndarray, torque: np.ndarray, actuator_names) -> None:
    """The motor-torque file format of :func:`read_torque_csv` (``%.17g``)."""
    table = np.column_stack([t, torque])
    with open(path, "w", encoding="utf-8", newline="") as fh:
        fh.write(",".join(["t", *actuator_names]) + "\n")
        row = ",".join(["%.17g"] * table.shape[1]) + "\n"
        fh.write((row * table.shape[0]) % tuple(table.ravel().tolist()))


def _intervals(t: np.ndarray, flags: np.ndarray) -> list[list[float]]:
    """[start, end] times of the runs of True samples."""
    out = []
    f = np.concatenate([[False], flags, [False]]).astype(int)
    d = np.diff(f)
    for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0]):
        out.append([float(t[a]), float(t[b - 1])])
    return out


def summary(mech: Mechanism, sim) -> dict:
    """The summary.json content of a simulation folder."""
    from .. import __version__
    t = sim.trajectory.t
    out = {"grmtool": __version__, "command": "simulate", **sim.info,
           "samples": int(t.shape[0]), "duration": float(t[-1] - t[0])}
    sat = {}
    what = "cut" if sim.commanded is not None else "exceeded"
    for a, name in enumerate(mech.actuator_names):
        sat[name] = {f"torque_limit_{what}": _intervals(t, sim.torque_limited[:, a]),
                     f"speed_limit_{what}": _intervals(t, sim.speed_limited[:, a]),
                     "samples_torque_limited": int(sim.torque_limited[:, a].sum()),
                     "samples_speed_limited": int(sim.speed_limited[:, a].sum()),
                     "peak_torque": float(np.abs(sim.motor_torque[:, a]).max())}
    out["actuators"] = sat
    if sim.error is not None:
        out["tracking_error"] = {
            name: {"max_abs": float(np.abs(sim.error[:, j]).max()),
                   "rms": float(np.sqrt(np.mean(sim.error[:, j] ** 2))),
                   "at": float(t[int(np.abs(sim.error[:, j]).argmax())])}
            for j, name in enumerate(mech.primary_joint_names)}
    return out


def write_simulation(mech: Mechanism, sim, target, *, force: bool = False) -> Path:
    """DIR/trajectory.csv (trajectory format), DIR/motors.csv (t, <actuator>: applied
    torques, the --torques format), DIR/commanded.csv (tracking) and DIR/summary.json;
    staged in a temporary folder and moved into place when complete."""
    target = Path(target)
    with staged_folder(target, force=force) as tmp:
        write_trajectory_csv(sim.trajectory, tmp / "trajectory.csv", mech.primary_joint_names)
        write_torque_csv(tmp / "motors.csv", sim.trajectory.t, sim.motor_torque,
                         mech.actuator_names)
        if sim.commanded is not None:
            write_torque_csv(tmp / "commanded.csv", sim.trajectory.t, sim.commanded,
                             mech.actuator_names)
        (tmp / "summary.json").write_text(json.dumps(summary(mech, sim), indent=2) + "\n",
                                          encoding="utf-8")
    return target
