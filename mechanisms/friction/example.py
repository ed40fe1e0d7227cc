"""The worked example of docs/friction.md: the shipped Bendix wrist with typical friction
(bendix-wrist-friction.yaml) against the frictionless run, on the shipped orientation
move. Run from the repository root:

    python mechanisms/friction/example.py

Prints the tables of docs/friction.md (numbers computed by grmtool's numpy reference).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

import grmtool
from grmtool.analysis import analyze
from grmtool.trajectory import read_trajectory_csv

HERE = Path(__file__).resolve().parent
MECH = HERE / "bendix-wrist-friction.yaml"
TRAJ = HERE.parent / "bendix-wrist-orient.csv"


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x * x)))


def main() -> None:
    mech = grmtool.load_mechanism(MECH)
    traj = read_trajectory_csv(TRAJ, mech.primary_joint_names)
    lossy = analyze(mech, traj, engine="numpy")
    plain = analyze(mech.without_friction(), traj, engine="numpy")
    fr = lossy.friction
    print(f"{lossy.samples} samples, {traj.t[-1] - traj.t[0]:g} s; fixed point: "
          f"{fr.iterations} iterations, last relative change {fr.change:.1e}")
    print("\n| actuator | RMS torque, frictionless [N m] | with friction [N m] | change |"
          " peak, frictionless [N m] | with friction [N m] |")
    print("|---|---|---|---|---|---|")
    for a in mech.actuator_names:
        x0, x1 = plain.motor_torque[a], lossy.motor_torque[a]
        print(f"| {a} | {rms(x0):.4f} | {rms(x1):.4f} | {100 * (rms(x1) / rms(x0) - 1):+.1f} % |"
              f" {np.abs(x0).max():.4f} | {np.abs(x1).max():.4f} |")
    times = [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75]
    idx = [int(np.argmin(np.abs(traj.t - t))) for t in times]
    print("\n| mesh | efficiency (H_V) | mean loss [mW] | peak loss [mW] | power-flow"
          " reversals | " + " | ".join(f"t = {t:g} s" for t in times) + " |")
    print("|---|---|---|---|---|" + "---|" * len(times))
    for u, name in enumerate(mech.gears.names):
        loss = fr.mesh_loss[:, u] * 1e3
        pitch = lossy.tangential.array[:, u] * mech.gears.radius_j[u] \
            * (lossy.joint_rate @ mech.gears.rotation_j[u])
        s = np.sign(pitch[np.abs(pitch) > 1e-9 * np.abs(pitch).max()])
        flips = int(np.count_nonzero(np.diff(s)))
        print(f"| {name} | {mech.friction.mesh_efficiency[u]:.4f} ({mech.friction.mesh_h_v[u]:.3f})"
              f" | {loss.mean():.2f} | {loss.max():.2f} | {flips} | "
              + " | ".join(f"{loss[i]:.2f}" for i in idx) + " |")
    e = lambda p: float(np.sum(p) * (traj.t[1] - traj.t[0]))   # noqa: E731  (uniform steps)
    print(f"\nenergy lost over the move: meshes {e(fr.mesh_loss.sum(axis=1)):.4f} J, bearings"
          f" {e(fr.bearing_loss.sum(axis=1)):.4f} J, rotors {e(fr.rotor_loss.sum(axis=1)):.4f} J;"
          f" motors' |P| {e(np.abs(lossy.motor_power.array).sum(axis=1)):.4f} J"
          f" (frictionless {e(np.abs(plain.motor_power.array).sum(axis=1)):.4f} J)")
    P0 = plain.motor_power.array
    share = (np.abs(P0) * (P0 < 0)).sum(axis=0) / np.abs(P0).sum(axis=0)
    print("share of each motor's |P| energy spent braking (frictionless run): "
          + ", ".join(f"{a} {100 * x:.0f} %" for a, x in zip(mech.actuator_names, share)))
    print(f"largest |power residual| {np.abs(lossy.power_residual).max():.1e} W")
    # which friction changes the RMS torques: one kind at a time
    from dataclasses import replace
    fm = mech.friction
    zero = {"bearing_mu": fm.bearing_mu * 0, "bearing_drag": fm.bearing_drag * 0}
    still = {"rotor_viscous": fm.rotor_viscous * 0, "rotor_coulomb": fm.rotor_coulomb * 0}
    lossless = {"mesh_efficiency": np.ones_like(fm.mesh_efficiency)}
    kinds = {"meshes only": {**zero, **still}, "bearings only": {**lossless, **still},
             "rotors only": {**lossless, **zero}}
    print("\n| friction | " + " | ".join(f"{a} RMS change" for a in mech.actuator_names) + " |")
    print("|---|" + "---|" * mech.n_actuators)
    for label, kw in kinds.items():
        r = analyze(replace(mech, friction=replace(fm, **kw)), traj, engine="numpy")
        print(f"| {label} | " + " | ".join(
            f"{100 * (rms(r.motor_torque[a]) / rms(plain.motor_torque[a]) - 1):+.1f} %"
            for a in mech.actuator_names) + " |")


if __name__ == "__main__":
    main()
