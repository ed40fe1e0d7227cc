"""Throughput of the numpy two-step method with friction against the frictionless run of
the same mechanism, in the same process (ratios; absolute numbers are noisy on a shared
machine). Usage: python benchmarks/friction.py [samples]  (default 20000)."""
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


def best(fn, repeat=3) -> float:
    times = []
    for _ in range(repeat):
        tic = time.perf_counter()
        fn()
        times.append(time.perf_counter() - tic)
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


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20000)
