"""Cold and warm wall time of `grmtool analyze` (the console script, a new process each).

    python benchmarks/coldwarm.py                       # 2e3 (the shipped example), 1e5, 1e6
    python benchmarks/coldwarm.py --sizes 2000 --plots  # the README's first command, with plots

cold: an empty kernel cache (a new ``GRMTOOL_CACHE_DIR``), as on a fresh install; warm:
the same command again, with what the cold run left in the cache. 2e3 is the shipped
``paper-3dof-reach.csv`` (2001 samples); the longer ones are smooth trajectories of
paper-3dof written as Parquet (see benchmarks/endtoend.py). Prints, per size: the wall
time of each run, whether it compiled a kernel (its announcement on stderr) and the
throughput.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from endtoend import make_trajectory  # noqa: E402

MECH = ROOT / "mechanisms" / "paper-3dof.yaml"
REACH = ROOT / "mechanisms" / "paper-3dof-reach.csv"


def console_script() -> str:
    exe = Path(sys.executable).with_name("grmtool")
    return str(exe) if exe.exists() else "grmtool"


def run(traj: Path, out: Path, cache: Path, plots: bool, engine: str) -> tuple[float, float, bool]:
    """(wall time, CPU time of the child, whether it compiled)."""
    import resource
    cmd = [console_script(), "analyze", str(MECH), str(traj), "--out", str(out), "--force",
           "--engine", engine]
    if not plots:
        cmd.append("--no-plots")
    env = dict(__import__("os").environ, GRMTOOL_CACHE_DIR=str(cache))
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    tic = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - tic
    ru2 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = ru2.ru_utime + ru2.ru_stime - ru.ru_utime - ru.ru_stime
    if p.returncode != 0:
        raise SystemExit(f"analyze failed ({p.returncode}): {p.stderr.strip()}")
    return wall, cpu, "compiling a kernel" in p.stderr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="2000,100000,1000000",
                    help="sample counts, comma separated (2000: the shipped example)")
    ap.add_argument("--plots", action="store_true", help="write the plots too")
    ap.add_argument("--engine", default="auto")
    args = ap.parse_args()
    print(f"grmtool analyze {MECH.name}, engine {args.engine},"
          f" {'with' if args.plots else 'without'} plots; wall time of the whole command")
    print("(wall time moves with the machine's load; the CPU time of the process much less)")
    print(f"{'samples':>9} {'cold wall':>9} {'cold CPU':>9} {'compiled':>8} {'warm wall':>9}"
          f" {'warm CPU':>9} {'compiled':>8} {'warm samples/s':>15}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in (int(float(s)) for s in args.sizes.split(",")):
            if n == 2000:
                traj, samples = REACH, 2001
            else:
                traj, samples = tmp / f"traj-{n}.parquet", n
                make_trajectory(traj, n, "parquet", ["waist", "shoulder", "elbow"])
            cache = tmp / f"cache-{n}"
            cold, cpu1, c1 = run(traj, tmp / f"out-{n}", cache, args.plots, args.engine)
            warm, cpu2, c2 = run(traj, tmp / f"out-{n}", cache, args.plots, args.engine)
            print(f"{samples:>9} {cold:>8.2f}s {cpu1:>8.2f}s {'yes' if c1 else 'no':>8}"
                  f" {warm:>8.2f}s {cpu2:>8.2f}s {'yes' if c2 else 'no':>8}"
                  f" {samples / warm:>15,.0f}", flush=True)


if __name__ == "__main__":
    main()
