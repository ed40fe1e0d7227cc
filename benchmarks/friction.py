"""Throughput of the numpy two-step method with friction against the frictionless run of
the same mechanism, in the same process (ratios; absolute numbers are noisy on a shared
machine). Usage: python benchmarks/friction.py [samples]  (default 20000).

Then the same for the generated kernel (``--kernel``, default on: the full two-step
outputs of ``grmtool.dynamics.kernels.run``, one thread, compiled first, the best of
seven runs of each, frictionless and lossy interleaved, in CPU time: the process's, so
that another process on a shared machine counts less), with typical friction
(``with_friction``) and on the shipped lossy Bendix wrist, at 10x the samples."""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import grmtool
from grmtool.analysis import inverse_dynamics
from grmtool.model.compile import compile_mechanism
from grmtool.model.friction import with_friction
from grmtool.schema import load_spec

ROOT = Path(__file__).resolve().parents[1]
MECHS = ["spur-1dof", "paper-3dof", "bendix-wrist", "ur5-bevel-wrist"]


def best(fn, repeat=3, clock=time.perf_counter) -> float:
    times = []
    for _ in range(repeat):
        tic = clock()
        fn()
        times.append(clock() - tic)
    return min(times)


def main(N: int) -> None:
    print(f"| mechanism | frictionless [samples/s] | with friction [samples/s] | ratio |"
          f" fixed-point rounds |")
    print("|---|---|---|---|---|")
    for name in MECHS:
        path = ROOT / "mechanisms" / f"{name}.yaml"
        spec, lines = load_spec(path)
        lossy = compile_mechanism(with_friction(spec), lines, str(path))
        plain = lossy.without_friction()
        rng = np.random.default_rng(0)
        th = [rng.normal(size=(N, plain.n_primary)) for _ in range(3)]
        t0 = best(lambda: inverse_dynamics(plain, *th, engine="numpy"))
        t1 = best(lambda: inverse_dynamics(lossy, *th, engine="numpy"))
        its = inverse_dynamics(lossy, *th, engine="numpy").friction.iterations
        print(f"| {name} | {N / t0:,.0f} | {N / t1:,.0f} | {t0 / t1:.2f} | {its} |")


def kernel_rows(N: int) -> None:
    """Generated kernel (constants as literals): frictionless vs with friction."""
    from grmtool.dynamics import kernels
    print()
    print("| generated kernel | frictionless [samples/s] | with friction [samples/s] | ratio |"
          " mean fixed-point rounds |")
    print("|---|---|---|---|---|")
    cases = []
    for name in MECHS:
        path = ROOT / "mechanisms" / f"{name}.yaml"
        spec, lines = load_spec(path)
        cases.append((name, compile_mechanism(with_friction(spec), lines, str(path))))
    cases.append(("bendix-wrist-friction (shipped)",
                  grmtool.load_mechanism(ROOT / "mechanisms" / "friction" /
                                         "bendix-wrist-friction.yaml")))
    for name, lossy in cases:
        plain = lossy.without_friction()
        rng = np.random.default_rng(0)
        th = [rng.normal(size=(N, plain.n_primary)) for _ in range(3)]
        outs = {}
        for m in (plain, lossy):             # compile (or load) first, outputs allocated
            outs[id(m)] = kernels.run(m, "literal", *th)
        t0 = t1 = np.inf                     # interleaved: a shared machine's load
        for _ in range(7):                   # changes by the second, hits both alike
            t0 = min(t0, best(lambda: kernels.run(plain, "literal", *th, out=outs[id(plain)]), 1,
                              time.process_time))
            t1 = min(t1, best(lambda: kernels.run(lossy, "literal", *th, out=outs[id(lossy)]), 1,
                              time.process_time))
        rounds = float(outs[id(lossy)]["fr_iterations"].mean())
        print(f"| {name} | {N / t0:,.0f} | {N / t1:,.0f} | {t0 / t1:.2f} | {rounds:.2f} |")


if __name__ == "__main__":
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    main(samples)
    kernel_rows(10 * samples)
