"""Per-sample cost of the two-step and simultaneous methods against mechanism size.

    python benchmarks/scaling.py [--n 2-12] [--layouts base,local] [--png docs/scaling.png]

For each member of the synthetic family of :mod:`benchmarks.synthetic` (n = 2 .. 12 planar
geared arms; layout "base": every motor on the base, joint i driven through an i-1 stage
gear train, 1 + n(n-1)/2 secondary links; layout "local": motor i on link i-1, 2n
secondary links), the mechanism is written to a YAML file, loaded with
``grmtool.load_mechanism`` and timed on random motion (theta ~ U(-pi, pi), rates ~ N(0, 2),
accelerations ~ N(0, 5)):

- two-step, ``engine="generated"`` (the kernel generated for that mechanism; its
  compilation, seconds per mechanism, is printed and not timed), N = 20000 samples;
- two-step, ``engine="compiled"`` (the topology kernel: one compile per topology), same samples;
- two-step, ``engine="numpy"`` (the array reference implementation), same samples;
- ``method="simultaneous"``, N = 2000 samples, fed to ``inverse_dynamics`` in batches of
  at most ``--sim-batch-bytes`` of system matrices (its dense (6J)^2 matrix per sample is
  1.75 MB for n = 12, so one call on 2000 samples would hold ~7 GB with its LU copy);

each after one warm-up call (numba compilation, per-mechanism flattening), in ``--passes``
round-robin passes over all cases (default 3; the two-step runs ``--repeat`` = 3 times per
pass, so best of 9; the simultaneous method best of 3). Times include
everything ``inverse_dynamics`` does (kinematics, all loads, checks). It prints a table
(and the same as markdown for docs/performance.md), fits the two-step cost to a line in n
and in size = moving links + meshes (slope, R^2), fits power laws c * x^p to all three
costs (p against n and against the number of moving links J), and plots us/sample against
n and against size, log y, to ``--png``.

Timing hygiene: BLAS is pinned to one thread (``--blas-threads``, set before numpy loads)
because the two-step kernel is single-threaded and because a multi-threaded OpenBLAS
batched solve of small matrices is several times slower on a loaded 2-core machine; and
every figure is the best of several runs spread over the whole benchmark, and by default
it is the process CPU time rather than the wall time (``--clock``), since the machine may be
shared with other jobs (the best run is the one least disturbed by them; the JSON output
has both clocks).
"""
from __future__ import annotations

import os
import sys


def _blas_threads(argv: list[str]) -> str:
    for i, a in enumerate(argv):
        if a == "--blas-threads" and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith("--blas-threads="):
            return a.split("=", 1)[1]
    return "1"


if __name__ == "__main__":              # before numpy is imported anywhere
    _t = _blas_threads(sys.argv[1:])
    for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_v] = _t

import argparse                         # noqa: E402
import json                             # noqa: E402
import tempfile                         # noqa: E402
import time                             # noqa: E402
from pathlib import Path                # noqa: E402

import numpy as np                      # noqa: E402
import yaml                             # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import grmtool                          # noqa: E402
from benchmarks.synthetic import geared_arm  # noqa: E402


def timed(fn) -> tuple[float, float]:
    """(wall, CPU) seconds of one call. The process CPU time is what the benchmark reports
    by default: with BLAS and the kernel single-threaded it is the compute time, less
    disturbed than the wall time by other jobs preempting this one on a shared machine."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def random_motion(rng: np.random.Generator, N: int, n: int):
    return (rng.uniform(-np.pi, np.pi, (N, n)), rng.normal(0.0, 2.0, (N, n)),
            rng.normal(0.0, 5.0, (N, n)))


def load(n: int, layout: str, tmp: Path):
    path = tmp / f"geared-arm-{layout}-{n}.yaml"
    path.write_text(yaml.safe_dump(geared_arm(n, layout), sort_keys=False), encoding="utf-8")
    return grmtool.load_mechanism(path)


def line_fit(x, y) -> tuple[float, float, float]:
    """Least-squares y = a + b x: (slope b, intercept a, R^2)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    b, a = np.polyfit(x, y, 1)
    r2 = 1.0 - np.sum((y - (a + b * x)) ** 2) / np.sum((y - y.mean()) ** 2)
    return float(b), float(a), float(r2)


def power_fit(x, y) -> tuple[float, float]:
    """Least-squares log y = log c + p log x: (exponent p, R^2 in log space)."""
    lx, ly = np.log(np.asarray(x, float)), np.log(np.asarray(y, float))
    p, lc = np.polyfit(lx, ly, 1)
    r2 = 1.0 - np.sum((ly - (lc + p * lx)) ** 2) / np.sum((ly - ly.mean()) ** 2)
    return float(p), float(r2)


class Case:
    """One family member, its samples and its timers (the minimum over all runs)."""

    def __init__(self, n: int, layout: str, args, tmp: Path):
        self.n, self.layout, self.args = n, layout, args
        self.mech = mech = load(n, layout, tmp)
        rng = np.random.default_rng(1000 + n)
        self.two = random_motion(rng, args.samples, n)
        self.simm = random_motion(rng, args.sim_samples, n)
        J = mech.n_joints
        self.batch = max(1, min(args.sim_samples, int(args.sim_batch_bytes // (8 * (6 * J) ** 2))))
        self.best = {k: [np.inf, np.inf] for k in ("generated", "two_step", "numpy", "sim")}
        # warm-up (compilation, flattening) and a check of what is being timed
        ID = grmtool.inverse_dynamics
        q, qd, qdd = (x[:200] for x in self.simm)
        tic = time.perf_counter()
        g = ID(mech, q, qd, qdd, engine="generated")
        self.compile_s = time.perf_counter() - tic
        a = ID(mech, q, qd, qdd, engine="compiled")
        b = ID(mech, q, qd, qdd, method="simultaneous")
        ID(mech, q, qd, qdd, engine="numpy")
        self.power_residual_rel = float(np.abs(a.power_residual).max()
                                        / np.abs(a.motor_power.array).max())
        self.torque_diff_rel = float(np.abs(a.motor_torque.array - b.motor_torque.array).max()
                                     / np.abs(b.motor_torque.array).max())
        self.generated_diff_rel = float(np.abs(g.motor_torque.array - a.motor_torque.array).max()
                                        / np.abs(a.motor_torque.array).max())

    def _record(self, key: str, fn) -> None:
        w, c = timed(fn)
        self.best[key][0] = min(self.best[key][0], w)
        self.best[key][1] = min(self.best[key][1], c)

    def run_once(self) -> None:
        mech, ID, args = self.mech, grmtool.inverse_dynamics, self.args
        q, qd, qdd = self.two
        for _ in range(args.repeat):
            self._record("generated", lambda: ID(mech, q, qd, qdd, engine="generated"))
            self._record("two_step", lambda: ID(mech, q, qd, qdd, engine="compiled"))
            self._record("numpy", lambda: ID(mech, q, qd, qdd, engine="numpy"))
        qs, qds, qdds = self.simm

        def sim():
            for s in range(0, args.sim_samples, self.batch):
                sl = slice(s, s + self.batch)
                r = ID(mech, qs[sl], qds[sl], qdds[sl], method="simultaneous")
                if r.inconsistent is not None and r.inconsistent.any():
                    raise RuntimeError(f"n={self.n}: simultaneous found no sign-consistent"
                                       f" solution for {int(r.inconsistent.sum())} samples")
        self._record("sim", sim)

    def row(self, clock: str) -> dict:
        k = 0 if clock == "wall" else 1
        mech, args = self.mech, self.args
        J, m = mech.n_joints, mech.gears.count
        r = {"layout": self.layout, "n": self.n, "links": J, "meshes": m, "size": J + m,
             "sim_batch": self.batch, "power_residual_rel": self.power_residual_rel,
             "torque_diff_rel": self.torque_diff_rel,
             "generated_diff_rel": self.generated_diff_rel, "compile_s": self.compile_s,
             "generated_us": 1e6 * self.best["generated"][k] / args.samples,
             "two_step_us": 1e6 * self.best["two_step"][k] / args.samples,
             "numpy_us": 1e6 * self.best["numpy"][k] / args.samples,
             "sim_us": 1e6 * self.best["sim"][k] / args.sim_samples}
        for key, (w, c) in self.best.items():
            N = args.sim_samples if key == "sim" else args.samples
            r[f"{key}_wall_us"], r[f"{key}_cpu_us"] = 1e6 * w / N, 1e6 * c / N
        r["ratio"] = r["sim_us"] / r["two_step_us"]
        return r


HEAD = ("n", "links", "meshes", "links+meshes", "generated [us]", "topology [us]",
        "numpy [us]", "simultaneous [us]", "sim / generated", "compile [s]")


def fmt_row(r: dict) -> list[str]:
    return [str(r["n"]), str(r["links"]), str(r["meshes"]), str(r["size"]),
            f"{r['generated_us']:.3f}", f"{r['two_step_us']:.2f}", f"{r['numpy_us']:.1f}",
            f"{r['sim_us']:.0f}", f"{r['sim_us'] / r['generated_us']:.0f}",
            f"{r['compile_s']:.1f}"]


def print_table(rows: list[dict]) -> None:
    head = HEAD + ("topology wall", "sim wall")
    w = [max(len(h), 8) for h in head]
    print("  ".join(h.rjust(k) for h, k in zip(head, w)))
    for r in rows:
        cells = fmt_row(r) + [f"{r['two_step_wall_us']:.2f}", f"{r['sim_wall_us']:.0f}"]
        print("  ".join(c.rjust(k) for c, k in zip(cells, w)))
    print(f"checks (200 samples each): largest power residual / peak motor power"
          f" {max(r['power_residual_rel'] for r in rows):.1e}; largest |two-step - simultaneous|"
          f" motor torque / peak {max(r['torque_diff_rel'] for r in rows):.1e};"
          f" |generated - topology| {max(r['generated_diff_rel'] for r in rows):.1e}")


def print_markdown(rows: list[dict]) -> None:
    print("| " + " | ".join(HEAD) + " |")
    print("|" + "|".join("---:" for _ in HEAD) + "|")
    for r in rows:
        print("| " + " | ".join(fmt_row(r)) + " |")


def fits(rows: list[dict]) -> dict:
    n = [r["n"] for r in rows]
    size = [r["size"] for r in rows]
    J = [r["links"] for r in rows]
    out = {}
    for key in ("generated_us", "two_step_us", "numpy_us", "sim_us"):
        y = [r[key] for r in rows]
        out[key] = {"line_n": line_fit(n, y), "line_size": line_fit(size, y),
                    "power_n": power_fit(n, y), "power_links": power_fit(J, y)}
    return out


def print_fits(layout: str, f: dict) -> None:
    names = {"generated_us": "two-step (generated)", "two_step_us": "two-step (topology)",
             "numpy_us": "two-step (numpy)",
             "sim_us": "simultaneous"}
    print(f"fits ({layout}): cost in us/sample")
    for key, label in names.items():
        d = f[key]
        b, a, r2 = d["line_n"]
        bs, as_, r2s = d["line_size"]
        pn, pr2 = d["power_n"]
        pj, pjr2 = d["power_links"]
        print(f"  {label:20s} line in n: {a:+.3g} + {b:.4g} n (R^2 {r2:.4f});"
              f" line in links+meshes: {as_:+.3g} + {bs:.4g} s (R^2 {r2s:.4f});"
              f" power law: ~ n^{pn:.2f} (R^2 {pr2:.3f}), ~ links^{pj:.2f} (R^2 {pjr2:.3f})")


def plot(results: dict[str, list[dict]], fit: dict[str, dict], png: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.4))
    style = {"base": "-", "local": "--"}
    series = (("generated_us", "two-step (generated kernel)", "C1", "D"),
              ("two_step_us", "two-step (topology kernel)", "C0", "o"),
              ("numpy_us", "two-step (numpy)", "C2", "s"),
              ("sim_us", "simultaneous", "C3", "^"))
    for layout, rows in results.items():
        n = np.array([r["n"] for r in rows])
        size = np.array([r["size"] for r in rows])
        tag = "all motors on base" if layout == "base" else "motors on the links"
        for key, label, colour, marker in series:
            y = np.array([r[key] for r in rows])
            kw = dict(color=colour, marker=marker, ls=style[layout], ms=4)
            ax1.plot(n, y, label=f"{label}, {tag}", **kw)
            ax2.plot(size, y, **kw)
        xs = np.linspace(size.min(), size.max(), 50)
        for key, name in (("generated_us", "generated"), ("two_step_us", "topology")):
            b, a, r2 = fit[layout][key]["line_size"]
            ax2.plot(xs, a + b * xs, color="k", lw=0.8, ls=style[layout],
                     label=f"line fit, {name} ({tag}): R$^2$={r2:.3f}")
    ax1.set_yscale("log")
    ax1.set_xlabel("degrees of freedom n")
    ax1.set_ylabel("time per sample [µs]")
    ax1.set_title("cost per sample vs n")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=7)
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("moving links + gear pairs")
    ax2.set_title("cost per sample vs mechanism size")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7)
    fig.suptitle("grmtool inverse dynamics: synthetic planar geared arms"
                 " (best of several runs, shared machine)", fontsize=10)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)


def parse_range(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(x) for x in text.split(",")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", default="2-12", help="dofs: a range 2-12 or a list 2,4,8")
    ap.add_argument("--layouts", default="base,local",
                    help="synthetic layouts to run: base (every motor on the base), local")
    ap.add_argument("--samples", type=int, default=20000, help="two-step samples")
    ap.add_argument("--sim-samples", type=int, default=2000, help="simultaneous samples")
    ap.add_argument("--passes", type=int, default=3,
                    help="round-robin passes over all cases (the simultaneous method is"
                         " timed once per pass)")
    ap.add_argument("--repeat", type=int, default=3, help="two-step runs per pass")
    ap.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                    help="report the best process CPU time (default) or wall time")
    ap.add_argument("--sim-batch-bytes", type=float, default=1.0e9,
                    help="largest system-matrix memory per simultaneous call")
    ap.add_argument("--blas-threads", default="1", help="BLAS threads (set before numpy loads)")
    ap.add_argument("--png", default="docs/scaling.png", help="plot file ('' for none)")
    ap.add_argument("--json", default="", help="also write the raw numbers here")
    args = ap.parse_args()
    ns = parse_range(args.n)
    layouts = [s for s in args.layouts.split(",") if s]
    print(f"BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS', '?')}; two-step N = {args.samples}"
          f" best of {args.passes * args.repeat}; simultaneous N = {args.sim_samples} best of"
          f" {args.passes}; clock {args.clock};"
          f" load average at start {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs", flush=True)
    results: dict[str, list[dict]] = {}
    fit: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as d:
        cases = [Case(n, layout, args, Path(d)) for layout in layouts for n in ns]
    print(f"compiled and warmed up {len(cases)} mechanisms", flush=True)
    # round robin: every pass times every case once, so a burst of load from other jobs
    # spoils one run of a few cases rather than every run of one case
    for p in range(args.passes):
        tic = time.perf_counter()
        for c in cases:
            c.run_once()
        print(f"  pass {p + 1}/{args.passes}: {time.perf_counter() - tic:.0f} s,"
              f" load average {os.getloadavg()[0]:.2f}", flush=True)
    for layout in layouts:
        results[layout] = [c.row(args.clock) for c in cases if c.layout == layout]
    print(f"load average at end {os.getloadavg()[0]:.2f}")
    for layout, rows in results.items():
        fit[layout] = fits(rows)
        print(f"\n== layout {layout} ==  (us per sample, {args.clock} time; links = moving"
              f" links)")
        print_table(rows)
        print()
        print_fits(layout, fit[layout])
        print("\nmarkdown:\n")
        print_markdown(rows)
    if args.png and len(ns) >= 2:
        plot(results, fit, Path(args.png))
        print(f"\nwrote {args.png}")
    if args.json:
        Path(args.json).write_text(json.dumps({"results": results, "fits": fit}, indent=1))
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
