"""The reader and the fixed costs at the end of a run, apart: CPU (and wall) seconds of

- ``read``: :func:`grmtool.trajectory.stream.iter_trajectory` alone over a Parquet file
  (the chunks' checks, units and arrays; under the run's memory settings), per 10⁶
  samples, best and worst of ``--repeat`` passes after a warm-up pass;
- ``plots``: :func:`grmtool.view.plots.analysis_plots` of the plots' thinned copy of the
  run (:class:`grmtool.output.thinned.Thinned`), in this process alone (``fork=False``)
  and with a forked child drawing the largest figures (this process's CPU; the child's
  is not counted, the wall time is the one that matters);
- ``page``: :func:`grmtool.view.reports.write_analysis_html` of the same copy.

    python benchmarks/fixed_costs.py TRAJ.parquet [--mechanism mechanisms/paper-3dof.yaml]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(fn):
    c, w = time.process_time(), time.perf_counter()
    out = fn()
    return time.process_time() - c, time.perf_counter() - w, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trajectory")
    ap.add_argument("--mechanism", default=str(ROOT / "mechanisms" / "paper-3dof.yaml"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    from grmtool import load_mechanism
    from grmtool.analysis import inverse_dynamics
    from grmtool.analysis.pipeline import arrow_system_pool, small_pages
    from grmtool.output.thinned import Thinned
    from grmtool.trajectory.stream import iter_trajectory
    from grmtool.view.plots import analysis_plots
    from grmtool.view.reports import write_analysis_html

    mech = load_mechanism(args.mechanism)

    def chunks():
        return iter_trajectory(args.trajectory, mech.primary_joint_names,
                               actuator_names=mech.actuator_names, structure_matrix=mech.A)

    def read_all():
        return sum(len(c.t) for c in chunks())
    with small_pages(), arrow_system_pool():
        read_all()
        runs = [timed(read_all) for _ in range(args.repeat)]
        n = runs[0][2]
        cpu = sorted(r[0] / n * 1e6 for r in runs)
        print(f"read: {cpu[0]:.3f}-{cpu[-1]:.3f} s CPU per 1e6 samples ({n} samples,"
              f" {args.repeat} passes)")
        thin = Thinned()
        for c in chunks():
            thin.add(inverse_dynamics(mech, c.theta, c.theta_d, c.theta_dd, t=c.t))
    res = thin.result()
    import inspect
    forks = (False, True) if "fork" in inspect.signature(analysis_plots).parameters else (None,)
    with tempfile.TemporaryDirectory() as tmp:
        for fork in forks * 2:
            folder = Path(tmp) / f"p{fork}"
            folder.mkdir(exist_ok=True)
            c, w, _ = timed(lambda: analysis_plots(res, folder) if fork is None
                            else analysis_plots(res, folder, fork=fork))
            print(f"plots ({res.samples} points, {'forked child' if fork else 'one process'}):"
                  f" {c:.3f} s CPU here, {w:.3f} s wall")
        summary = {"mechanism": mech.name, "samples": res.samples, "plot_stride": thin.stride}
        c, w, _ = timed(lambda: write_analysis_html(res, summary, Path(tmp)))
        print(f"page: {c:.3f} s CPU, {w:.3f} s wall")


if __name__ == "__main__":
    main()
