"""Speed of the exact reduced mass matrix M(θ) (and the bias h) over N samples, beside
Pinocchio's crba on the spanning tree.

    python benchmarks/mass_matrix.py [--mechanism mechanisms/paper-3dof.yaml] [--samples 100000]

Rows (best of --repeat, one core: BLAS pinned to one thread):
- grmtool mass_matrix: M = Gᵀ H G (CRBA on the tree), the compiled engine (numba, one
  pass per sample; compiled once, cached) and the numpy reference (batched arrays);
- grmtool mass_matrix, actuator coordinates: M_Q = A⁻¹ M A⁻ᵀ;
- grmtool bias_forces: h = Gᵀ τ_tree(θ, G θ̇, 0) (reference kinematics, numpy);
- Pinocchio crba on the spanning tree, one call per sample (H only: no Gᵀ H G, so it
  does less than the first row), and the same with Gᵀ H G per sample.
Checks that the two agree (max |M − Gᵀ crba G|) on the timed samples. Not a test.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: one core

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "crosscheck"))


def best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        tic = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - tic)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mechanism", default=str(ROOT / "mechanisms" / "paper-3dof.yaml"))
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import numpy as np
    import pinocchio as pin
    from pin_tree import build_tree

    import grmtool
    from grmtool.dynamics.mass_matrix import bias_forces, mass_matrix

    mech = grmtool.load_mechanism(args.mechanism)
    tree = build_tree(args.mechanism)
    N, n = args.samples, mech.n_primary
    rng = np.random.default_rng(0)
    theta, theta_d = rng.uniform(-np.pi, np.pi, (2, N, n))
    G = mech.G
    idx = tree.index(mech.joint_names)
    Q = np.zeros((N, tree.model.nv))
    Q[:, idx] = theta @ G.T
    model, data = tree.model, tree.data

    def pin_crba():
        for s in range(N):
            pin.crba(model, data, Q[s])

    out = np.empty((N, n, n))

    def pin_crba_reduced():
        for s in range(N):
            H = pin.crba(model, data, Q[s])
            H = np.triu(H) + np.triu(H, 1).T
            Hs = H[np.ix_(idx, idx)]
            out[s] = G.T @ Hs @ G

    mass_matrix(mech, theta[:2])                 # compile (or load) the kernel once
    rows = [
        ("grmtool mass_matrix (joints, compiled)",
         best_of(lambda: mass_matrix(mech, theta), args.repeat)),
        ("grmtool mass_matrix (joints, numpy)",
         best_of(lambda: mass_matrix(mech, theta, engine="numpy"), args.repeat)),
        ("grmtool mass_matrix (actuators)",
         best_of(lambda: mass_matrix(mech, theta, "actuators"), args.repeat)),
        ("grmtool bias_forces", best_of(lambda: bias_forces(mech, theta, theta_d), args.repeat)),
        ("Pinocchio crba per sample (tree H only)", best_of(pin_crba, args.repeat)),
        ("Pinocchio crba per sample + Gᵀ H G", best_of(pin_crba_reduced, 1)),
    ]
    M = mass_matrix(mech, theta)
    err = float(np.abs(M - out).max() / np.abs(M).max())
    print(f"{mech.name}: {mech.n_links - 1} moving links (tree dof {mech.n_joints}), n = {n},"
          f" N = {N} samples, one core")
    print(f"{'':44} {'time [s]':>9} {'samples/s':>12}")
    for name, sec in rows:
        print(f"{name:44} {sec:9.3f} {N / sec:12.3g}")
    print(f"max |M - Gᵀ crba G| / max |M| = {err:.2e}")


if __name__ == "__main__":
    main()
