"""Throughput of grmtool's full two-step analysis against the baselines of the
performance issue, all measured in this one run, one core.

    python benchmarks/run.py [--samples 1000000] [--mechanism mechanisms/paper-3dof.yaml]

Rows (samples/s, best of --repeat; the kernels into preallocated outputs and Pinocchio
run in rounds, each once per round in turn, so that a slow spell of the machine falls
on all of them alike; the calls into new arrays run back to back, see ``new_memory``):
- grmtool two-step, the mechanism's generated kernel, through ``inverse_dynamics``:
  motor torques + every mesh force + every joint reaction + energies and power/axial
  residuals (the full analysis, in process, into new output arrays);
- the same kernel writing into preallocated output arrays (as Pinocchio's tau is);
- the topology kernel (``engine="compiled"``: the same generated source with the model's
  constants as an argument, one compile per topology), both ways;
- grmtool two-step, numpy reference implementation;
- grmtool simultaneous method (all balance equations per sample, batched);
- Pinocchio rneaInParallel(1, ModelPool(model, 1), q, v, a, tau) on the mechanism's
  spanning tree (torques only), with (nv, N) Fortran-ordered arrays;
- Pinocchio rnea called once per sample from a Python loop.
Prints ratios against the issue's targets, and the peak resident memory. The last table
runs grmtool's full loads in threads over samples (``--threads 1,2``) and
rneaInParallel at the same thread counts, in the same run (do not pin it to one core). Pinning to one
core: run under ``taskset -c 0`` for the issue's "one core" (the script sets numba and
BLAS to one thread).
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "crosscheck"))


def best(fn, repeat: int) -> float:
    return best_of({"x": fn}, repeat)["x"]


def best_of(fns: dict, repeat: int) -> dict:
    """Best time of each function over ``repeat`` rounds, each round running all in turn."""
    t = {k: float("inf") for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            tic = time.perf_counter()
            fn()
            t[k] = min(t[k], time.perf_counter() - tic)
    return t


def new_memory(shape, idle: float) -> float:
    """Seconds to allocate and first write (once per page) an array of ``shape``, after
    ``idle`` seconds of sleep since the same amount was freed."""
    from grmtool.dynamics.fast import prefaulted
    prefaulted(shape)                    # (freed at once)
    time.sleep(idle)
    tic = time.perf_counter()
    prefaulted(shape)
    return time.perf_counter() - tic


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mechanism", default=str(ROOT / "mechanisms" / "paper-3dof.yaml"))
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", default="1,2",
                    help="thread counts of the last table (grmtool and rneaInParallel)")
    args = ap.parse_args()
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")   # before numpy: one core
    import numpy as np
    import grmtool
    import pinocchio as pin
    from pin_tree import build_tree

    from grmtool.dynamics.parallel import set_threads
    set_threads(1)                      # the first table: one thread
    mech = grmtool.load_mechanism(args.mechanism)
    tree = build_tree(args.mechanism)
    N, n = args.samples, mech.n_primary
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.normal(size=(3, N, n))
    from grmtool.dynamics.fast import two_step_fast
    from grmtool.dynamics.generated import two_step_generated
    ID = grmtool.inverse_dynamics
    ID(mech, q[:10], qd[:10], qdd[:10], engine="generated")     # compile (or load) once
    ID(mech, q[:10], qd[:10], qdd[:10], engine="compiled")
    gen_out = two_step_generated(mech, q, qd, qdd)
    fast_out = two_step_fast(mech, q, qd, qdd)

    # Pinocchio on the spanning tree with the constrained motion (torques only)
    cols = [tree.index(mech.joint_names)]
    nv = tree.model.nv
    def tree_arrays(x):
        out = np.zeros((nv, x.shape[0]), order="F")
        out[cols[0], :] = (x @ mech.G.T).T
        return out
    Q, V, A = tree_arrays(q), tree_arrays(qd), tree_arrays(qdd)
    TAU = np.zeros((nv, N), order="F")
    pool = pin.ModelPool(tree.model, 1)
    # kernels into preallocated outputs, and Pinocchio: interleaved rounds
    t = best_of({
        "gen_pre": lambda: two_step_generated(mech, q, qd, qdd, out=gen_out),
        "fast_pre": lambda: two_step_fast(mech, q, qd, qdd, out=fast_out),
        "pin": lambda: pin.rneaInParallel(1, pool, Q, V, A, TAU),
    }, args.repeat)
    # the full API call, new output arrays each call: back to back (see new_memory below)
    del gen_out, fast_out
    t["gen"] = best(lambda: ID(mech, q, qd, qdd), args.repeat)             # auto: generated
    t["fast"] = best(lambda: ID(mech, q, qd, qdd, engine="compiled"), args.repeat)
    rows = [("grmtool two-step, generated kernel (full loads)", N / t["gen"]),
            ("  same, preallocated outputs (as Pinocchio's tau)", N / t["gen_pre"]),
            ("grmtool two-step, topology kernel (compiled)", N / t["fast"]),
            ("  same, preallocated outputs", N / t["fast_pre"])]
    n_ref = min(N, 200_000)
    t_np = best(lambda: grmtool.inverse_dynamics(mech, q[:n_ref], qd[:n_ref], qdd[:n_ref],
                                                 engine="numpy"), 1)
    rows.append(("grmtool two-step, numpy reference", n_ref / t_np))
    n_sim = min(N, 50_000)
    t_sim = best(lambda: grmtool.inverse_dynamics(mech, q[:n_sim], qd[:n_sim], qdd[:n_sim],
                                                  method="simultaneous"), 1)
    rows.append(("grmtool simultaneous", n_sim / t_sim))

    rows.append(("Pinocchio rneaInParallel, 1 thread (torques only)", N / t["pin"]))
    n_loop = min(N, 50_000)
    model, data = tree.model, tree.data
    def loop():
        for s in range(n_loop):
            pin.rnea(model, data, Q[:, s], V[:, s], A[:, s])
    t_loop = best(loop, 1)
    rows.append(("Pinocchio rnea, Python loop per sample", n_loop / t_loop))

    print(f"{mech.name}: {mech.n_links - 1} moving links, {mech.gears.count} gear pairs,"
          f" N = {N:,} samples")
    print(f"| {'what':<52} | {'samples/s':>12} | {'first row is':>20} |")
    print(f"|{'-' * 54}|{'-' * 14}|{'-' * 22}|")
    for name, rate in rows:
        ratio = rows[0][1] / rate
        print(f"| {name:<52} | {rate:>12,.0f} | {ratio:>19.2f}x |")
    rate = dict(rows)
    pin_rate = rate["Pinocchio rneaInParallel, 1 thread (torques only)"]
    full, pre = rows[0][1], rows[1][1]
    print(f"target 1: full loads / Pinocchio rneaInParallel = {full / pin_rate:.2f}x"
          f" (new outputs), {pre / pin_rate:.2f}x (preallocated, as tau); target 2x")
    print(f"          full loads / simultaneous = {full / rate['grmtool simultaneous']:.0f}x;"
          f" target 20x")
    from grmtool.dynamics.generated import output_rows
    shape = (output_rows(mech)["_count"], N)
    print(f"new output arrays ({8 * shape[0] * N / 1e6:,.0f} MB) first written:"
          f" {new_memory(shape, 0.0):.3f} s back to back, {new_memory(shape, 3.0):.3f} s after"
          f" 3 s idle (a virtual machine may hand freed memory back to its host, which then"
          f" faults it in anew)")
    thread_table(mech, ID, q, qd, qdd, pin, tree, Q, V, A, TAU, N,
                 [int(k) for k in args.threads.split(",")], args.repeat)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory: {rss:,.0f} MB")


def thread_table(mech, ID, q, qd, qdd, pin, tree, Q, V, A, TAU, N, counts, repeat) -> None:
    """grmtool's full loads (generated kernel, threads over samples, grmtool.dynamics.parallel,
    new outputs), the same kernel in threads into reused outputs (as Pinocchio's tau) and
    Pinocchio's rneaInParallel at the same thread counts. The calls into existing memory
    (reused outputs, Pinocchio's tau) run in interleaved rounds; the calls into new
    arrays back to back, as in the first table (memory freed and left idle for a second
    or two is handed back to this virtual machine's host and faults in ~40x slower)."""
    from grmtool.dynamics.parallel import BufferRing, set_threads
    from grmtool.analysis.engine import run_compiled_threads
    pools = {k: pin.ModelPool(tree.model, k) for k in counts}
    ring = BufferRing(1)

    def grm(k):
        set_threads(k)
        ID(mech, q, qd, qdd, engine="generated")
    fns = {}
    for k in counts:
        fns[f"reused {k}"] = (lambda k=k: run_compiled_threads(
            mech, q, qd, qdd, engine="generated", n_threads=k, buffers=ring))
        fns[f"pin {k}"] = (lambda k=k: pin.rneaInParallel(k, pools[k], Q, V, A, TAU))
    t = best_of(fns, repeat)            # into existing memory: interleaved rounds
    for k in counts:                    # new output arrays: back to back (see new_memory)
        t[f"grmtool {k}"] = best(lambda k=k: grm(k), repeat)
    set_threads(1)
    print(f"threads (os.sched_getaffinity: {len(os.sched_getaffinity(0))} cores;"
          f" load average {os.getloadavg()[0]:.1f}):")
    print("| threads | grmtool full loads [samples/s] | into reused outputs [samples/s]"
          " | rneaInParallel [samples/s] | full loads / rneaInParallel"
          " | reused outputs / rneaInParallel |")
    print("|---:|---:|---:|---:|---:|---:|")
    for k in counts:
        g, r, p = N / t[f"grmtool {k}"], N / t[f"reused {k}"], N / t[f"pin {k}"]
        print(f"| {k} | {g:,.0f} | {r:,.0f} | {p:,.0f} | {g / p:.2f}x | {r / p:.2f}x |")
    k0, k1 = counts[0], counts[-1]
    print(f"speed-up {k0} -> {k1} threads: grmtool {t[f'grmtool {k0}'] / t[f'grmtool {k1}']:.2f}x"
          f" (target 1.8x), into reused outputs {t[f'reused {k0}'] / t[f'reused {k1}']:.2f}x,"
          f" rneaInParallel {t[f'pin {k0}'] / t[f'pin {k1}']:.2f}x")


if __name__ == "__main__":
    main()
