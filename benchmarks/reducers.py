"""Mechanisms with reducers run on the numpy engine (the compiled kernels have no reducer
yet): its cost per sample on the shipped reducer arm beside two gear-only mechanisms of
similar size, measured in the same run (best of 3, 20 000 random samples).

    PYTHONPATH=. python benchmarks/reducers.py
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import grmtool

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    rng = np.random.default_rng(0)
    for name in ("reducer-arm-sized", "ur5-bevel-wrist", "paper-3dof"):
        m = grmtool.load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
        N = 20_000
        q, qd, qdd = rng.normal(size=(3, N, m.n_primary))
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            grmtool.inverse_dynamics(m, q, qd, qdd, engine="numpy")
            best = min(best, time.perf_counter() - t0)
        print(f"{name}: {m.n_links} links, {m.gears.count} gear pairs, {m.reducers.count}"
              f" reducers: numpy {best / N * 1e6:.1f} µs/sample")


if __name__ == "__main__":
    main()
