"""Where a `grmtool analyze --summary-only` chunk's time goes, stage by stage, on one
thread: reading the trajectory, the kernel (into reused buffers), the summary's peaks
pass (:meth:`grmtool.sink._Peaks.add_specs`) and the load spectra
(:meth:`grmtool.spectra.SpectraCollector.add`), each timed on its own (process CPU time
and wall time), and printed per 10⁶ samples.

    python benchmarks/reductions.py TRAJ.parquet [--mechanism mechanisms/paper-3dof.yaml]

Make the trajectory with, e.g. (1 000 001 samples):

    grmtool trajectory mechanisms/paper-3dof.yaml --out m1.parquet --via 60,20,-30 \\
        --return --duration 1 --dwell 0.5 --repeat 400

The first chunk is left out of the figures (first touch of the buffers, kernel and
compiled reductions loaded from their caches).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trajectory")
    ap.add_argument("--mechanism", default=str(ROOT / "mechanisms" / "paper-3dof.yaml"))
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()

    from grmtool.analysis import inverse_dynamics
    from grmtool import load_mechanism
    from grmtool.parallel import BufferRing, set_threads
    from grmtool.sink import SPECTRA_QUEUE, SUMMARY_GROUPS, _Peaks, _peak_specs
    from grmtool.spectra import SpectraCollector
    from grmtool.trajectory.stream import iter_trajectory

    set_threads(args.threads)
    mech = load_mechanism(args.mechanism)
    chunks = iter_trajectory(args.trajectory, mech.primary_joint_names,
                             actuator_names=mech.actuator_names, structure_matrix=mech.A)
    ring = BufferRing(SPECTRA_QUEUE + 2)
    peaks = {g: _Peaks() for g in SUMMARY_GROUPS}
    spectra = SpectraCollector(mech)
    stages = ("read", "kernel", "peaks", "spectra")
    cpu = dict.fromkeys(stages, 0.0)
    wall = dict.fromkeys(stages, 0.0)
    counted = 0
    first = True

    def timed(stage, fn, *a):
        c, w = time.process_time(), time.perf_counter()
        out = fn(*a)
        if not first:
            cpu[stage] += time.process_time() - c
            wall[stage] += time.perf_counter() - w
        return out

    while True:
        traj = timed("read", next, chunks, None)
        if traj is None:
            break
        r = timed("kernel", lambda: inverse_dynamics(
            mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t, rates_derived=traj.rates_derived,
            engine="generated", buffers=ring))

        def summary():
            bearing = None
            for name in SUMMARY_GROUPS:
                names, specs = _peak_specs(name, r)
                made = peaks[name].add_specs(r.t, names, specs)
                if name == "bearings":
                    bearing = {n: made[c] if c in made else
                               (np.abs(specs[c][0]) if n.endswith(".axial") else specs[c][0])
                               for c, n in enumerate(names)
                               if n.endswith((".radial", ".axial", ".tilt"))}
            return bearing
        bearing = timed("peaks", summary)
        timed("spectra", spectra.add, r, bearing)
        if not first:
            counted += r.samples
        first = False
    scale = 1e6 / max(counted, 1)
    print(f"{counted} samples timed (first chunk left out), threads {args.threads}")
    print(f"{'stage':>10} {'CPU s/1e6':>10} {'wall s/1e6':>11}")
    for s in stages:
        print(f"{s:>10} {cpu[s] * scale:10.3f} {wall[s] * scale:11.3f}")
    print(f"{'total':>10} {sum(cpu.values()) * scale:10.3f} {sum(wall.values()) * scale:11.3f}")


if __name__ == "__main__":
    main()
