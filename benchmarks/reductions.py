"""Where the time of `grmtool analyze --summary-only` goes, stage by stage, per 10⁶
samples: the streaming loop of :func:`grmtool.analysis.analyze_file` (reading, the
kernel into reused buffers, an :class:`grmtool.output.sink.AnalysisSink` with ``summary_only``)
run in this process on one thread, under the memory settings of a run
(:func:`grmtool.analysis.pipeline.small_pages`, ``arrow_system_pool``), each stage timed
where it runs (process CPU time and wall time):

- ``read``: the next chunk of the trajectory file;
- ``kernel``: the generated kernel (:func:`grmtool.analysis.engine.run_compiled_threads`);
- ``angles+power``: the rest of :func:`grmtool.analysis.inverse_dynamics` (joint angles
  and rates ``G θ``, motor power, the Results);
- ``peaks``: the summary's peaks, times and RMS (:meth:`grmtool.output.sink._Peaks.add_specs`);
- ``spectra``: the load spectra (:meth:`grmtool.output.spectra.SpectraCollector.add`);
- ``sink rest``: the rest of :meth:`grmtool.output.sink.AnalysisSink.add` (residuals, the
  thinned copy for the plots);
- ``finish``: :meth:`grmtool.output.sink.AnalysisSink.finish` without plots (rainflow residue,
  spectrum files, summary.json), once per run, not scaled.

The chunks while the buffer ring is filled (their outputs first touch new memory) are
timed apart (``first chunks``), the others give the per-10⁶ figures.

``CPU`` is the process's CPU time while the stage runs, ``own CPU`` that of the thread
that runs it: the difference is other threads' work meanwhile, e.g. OpenBLAS's worker
threads, which spin for a while after each multithreaded BLAS call (the joint angles
``G θ`` of each chunk) and so are billed to the stages after it (peaks, spectra) unless
``OPENBLAS_NUM_THREADS=1``.

    python benchmarks/reductions.py TRAJ.parquet [--mechanism mechanisms/paper-3dof.yaml]

Make the trajectory with, e.g. (1 000 001 samples):

    grmtool trajectory mechanisms/paper-3dof.yaml --out m1.parquet --via 60,20,-30 \\
        --return --duration 1 --dwell 0.5 --repeat 400
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("read", "kernel", "angles+power", "peaks", "spectra", "sink rest")


class Clock:
    """CPU and wall seconds per stage; nested stages are taken out of their parent."""

    def __init__(self):
        self.cpu = dict.fromkeys(STAGES, 0.0)
        self.own = dict.fromkeys(STAGES, 0.0)
        self.wall = dict.fromkeys(STAGES, 0.0)
        self.on = False
        self.stack: list[list[float]] = []

    def wrap(self, stage, fn):
        def timed(*a, **k):
            c, o, w = time.process_time(), time.thread_time(), time.perf_counter()
            self.stack.append([0.0, 0.0, 0.0])
            try:
                return fn(*a, **k)
            finally:
                inner_c, inner_o, inner_w = self.stack.pop()
                dc, do = time.process_time() - c, time.thread_time() - o
                dw = time.perf_counter() - w
                if self.on:
                    self.cpu[stage] += dc - inner_c
                    self.own[stage] += do - inner_o
                    self.wall[stage] += dw - inner_w
                if self.stack:
                    self.stack[-1][0] += dc
                    self.stack[-1][1] += do
                    self.stack[-1][2] += dw
        return timed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trajectory")
    ap.add_argument("--mechanism", default=str(ROOT / "mechanisms" / "paper-3dof.yaml"))
    args = ap.parse_args()

    import grmtool.analysis as an
    import grmtool.analysis.solve as solve
    import grmtool.dynamics.parallel as par
    from grmtool import load_mechanism
    from grmtool.analysis.pipeline import arrow_system_pool, small_pages
    from grmtool.output.sink import SPECTRA_QUEUE, AnalysisSink, TableOptions, _Peaks
    from grmtool.output.spectra import SpectraCollector
    from grmtool.trajectory.stream import iter_trajectory

    par.set_threads(1)
    clock = Clock()
    solve.run_compiled_threads = clock.wrap("kernel", solve.run_compiled_threads)
    _Peaks.add_specs = clock.wrap("peaks", _Peaks.add_specs)
    SpectraCollector.add = clock.wrap("spectra", SpectraCollector.add)
    AnalysisSink.add = clock.wrap("sink rest", AnalysisSink.add)
    inverse = clock.wrap("angles+power", an.inverse_dynamics)

    mech = load_mechanism(args.mechanism)
    chunks = iter_trajectory(args.trajectory, mech.primary_joint_names,
                             actuator_names=mech.actuator_names, structure_matrix=mech.A)
    read = clock.wrap("read", next)
    ring = par.BufferRing(SPECTRA_QUEUE + 2)
    warm = SPECTRA_QUEUE + 2
    counted = done = 0
    tic = time.perf_counter()
    c0 = time.process_time()
    first = None
    with tempfile.TemporaryDirectory() as tmp, small_pages(), arrow_system_pool():
        with AnalysisSink(Path(tmp) / "o", plots=False, tables=TableOptions(summary_only=True),
                          spectra=SpectraCollector(mech)) as sink:
            while True:
                if done == warm and first is None:
                    first = (time.process_time() - c0, time.perf_counter() - tic)
                    clock.on = True
                traj = read(chunks, None)
                if traj is None:
                    break
                r = inverse(mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t,
                            rates_derived=traj.rates_derived, engine="generated",
                            buffers=ring)
                sink.add(r)
                done += 1
                if clock.on:
                    counted += r.samples
            c, w = time.process_time(), time.perf_counter()
            sink.finish({})
            fin = (time.process_time() - c, time.perf_counter() - w)
    scale = 1e6 / max(counted, 1)
    print(f"{counted} samples in the figures; one thread")
    print(f"{'stage':>14} {'CPU s/1e6':>10} {'own CPU':>8} {'wall s/1e6':>11}")
    for s in STAGES:
        print(f"{s:>14} {clock.cpu[s] * scale:10.3f} {clock.own[s] * scale:8.3f} "
              f"{clock.wall[s] * scale:11.3f}")
    print(f"{'total':>14} {sum(clock.cpu.values()) * scale:10.3f} "
          f"{sum(clock.own.values()) * scale:8.3f} {sum(clock.wall.values()) * scale:11.3f}")
    import os
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}; "
          f"load average {os.getloadavg()[0]:.2f}")
    if first:
        print(f"first {warm} chunks (buffers first touched, kernel loaded): "
              f"{first[0]:.3f} s CPU, {first[1]:.3f} s wall")
    print(f"finish (no plots): {fin[0]:.3f} s CPU, {fin[1]:.3f} s wall")


if __name__ == "__main__":
    main()
