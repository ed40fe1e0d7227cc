"""Variants per second of `grmtool sweep` on a LocalCluster, and its overhead per variant
against running the same variants one by one in this process.

    python benchmarks/sweep.py [mechanisms/paper-3dof-sweep.yaml] [--n 1000] [--workers N]
                               [--engine auto|generated|compiled|numpy] [--batch-sizes auto,1]
    python benchmarks/sweep.py --n 10000 --rss --rows 20 --engine compiled   # memory only

``--rss``: run the variants in this process only and print the resident memory every
tenth of them (a sweep worker's memory must stay flat: no cache may keep a variant's
Mechanism alive); ``--rows R`` cuts the trajectories to their first R samples.

``--n N`` replaces the file's samples by N random draws (seeded) of its parameters, for
a sweep long enough to time.

Steps: plan the sweep; run every variant in this process (after one warm-up variant, so
that a compiled engine's JIT is not counted) -> in-process time per variant; start a
LocalCluster (processes, one thread each, 127.0.0.1) and warm every worker the same way;
run the whole sweep on it (part files in a temporary folder), once per batch size ->
variants per second. Overhead per variant = (wall time x workers) / variants - in-process
time per variant: the worker time a variant costs beyond its analysis in this process
(task scheduling, pickling batches and rows, writing the parts, idle workers at the
end, and a variant running slower on a busy worker). "Of which Dask" subtracts the
variants' own time as measured on the workers instead, leaving the orchestration alone.
Cluster start-up and warm-up are printed apart. Wall times move with the machine's load
(other processes take cores from the workers); CPU time per variant (this process,
which also runs the scheduler, plus every worker process) does much less, so the CPU
overhead per variant is printed too. Not a test: a measurement.
"""
from __future__ import annotations

import argparse
import logging
import statistics
import tempfile
import time
from pathlib import Path


def _cpu() -> float:
    return time.process_time()


def _warm(ctx, variant):
    from grmtool.sweep.run import evaluate_variant
    return evaluate_variant(ctx, variant)["status"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep", nargs="?", default="mechanisms/paper-3dof-sweep.yaml")
    ap.add_argument("--workers", type=int, default=None, help="default: one per CPU")
    ap.add_argument("--engine", default="auto", choices=["auto", "generated", "compiled", "numpy"])
    ap.add_argument("--n", type=int, default=None, help="N random variants instead")
    ap.add_argument("--rss", action="store_true", help="in-process memory over the variants only")
    ap.add_argument("--rows", type=int, default=None, help="cut the trajectories to R samples")
    ap.add_argument("--batch-sizes", default="auto",
                    help="comma-separated variants per task, 'auto' = the default")
    args = ap.parse_args()

    from distributed import Client, LocalCluster

    from grmtool.sweep import plan_sweep, run_sweep
    from grmtool.sweep.run import auto_batch_size, evaluate_variant, local_workers, with_engine

    sweep = Path(args.sweep)
    tmpdir = tempfile.TemporaryDirectory()
    if args.n or args.rows:
        import yaml

        from grmtool.schema.yamlio import load_yaml
        data, _ = load_yaml(sweep)
        if args.n:
            data["samples"] = {"method": "random", "n": args.n, "seed": 1}
        data["mechanism"] = str((sweep.parent / data["mechanism"]).resolve())
        data["trajectories"] = [str((sweep.parent / t).resolve()) for t in data["trajectories"]]
        if args.rows:
            cut = []
            for i, t in enumerate(data["trajectories"]):
                lines = Path(t).read_text().splitlines()[: args.rows + 1]
                short = Path(tmpdir.name) / f"traj{i}.csv"
                short.write_text("\n".join(lines) + "\n")
                cut.append(str(short))
            data["trajectories"] = cut
        sweep = Path(tmpdir.name) / sweep.name
        sweep.write_text(yaml.safe_dump(data, sort_keys=False))
    plan = plan_sweep(sweep)
    ctx = with_engine(plan.context, args.engine)
    n = plan.n
    workers = args.workers or local_workers()
    samples = plan.info["samples"]
    print(f"{args.sweep}{f' (random, n={args.n})' if args.n else ''}: {n} variants x {samples} samples, engine {args.engine},"
          f" {workers} workers")

    if args.rss:
        _rss_over_variants(ctx, plan.variants)
        return
    tic = time.perf_counter()
    evaluate_variant(ctx, plan.variants[0])
    warm_in = time.perf_counter() - tic
    tic, cpu = time.perf_counter(), time.process_time()
    rows = [evaluate_variant(ctx, v) for v in plan.variants]
    t_in = (time.perf_counter() - tic) / n
    cpu_in = (time.process_time() - cpu) / n
    print(f"in process : {1e3 * t_in:7.2f} ms/variant = {1 / t_in:7.1f} variants/s"
          f"   (median variant {1e3 * statistics.median(r['seconds'] for r in rows):.2f} ms;"
          f" first-variant warm-up {warm_in:.1f} s; CPU {1e3 * cpu_in:.2f} ms/variant)")

    tic = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None,
                           silence_logs=logging.CRITICAL)
    client = Client(cluster)
    start = time.perf_counter() - tic
    tic = time.perf_counter()
    client.run(_warm, ctx, plan.variants[0])
    warm = time.perf_counter() - tic
    print(f"not counted: cluster start {start:.1f} s, worker warm-up {warm:.1f} s")
    try:
        for text in args.batch_sizes.split(","):
            size = auto_batch_size(n, workers) if text == "auto" else int(text)
            cpu0 = time.process_time() + sum(client.run(_cpu).values())
            with tempfile.TemporaryDirectory() as tmp:
                out = run_sweep(plan, Path(tmp) / "out", client=client, engine=args.engine,
                                batch_size=size)
            cpu = (time.process_time() + sum(client.run(_cpu).values()) - cpu0) / n
            assert out.complete and not out.failed, out.failed
            wall = out.seconds
            on_workers = statistics.fmean(r["seconds"] for r in out.rows)
            rate = n / wall
            overhead = wall * workers / n - t_in
            dask_only = wall * workers / n - on_workers
            print(f"LocalCluster, {size:3d} variants/batch: {1e3 * wall / n:7.2f} ms/variant ="
                  f" {rate:7.1f} variants/s, speed-up {t_in * rate:.2f}x of {workers};"
                  f" overhead {1e3 * overhead:6.2f} ms/variant ({100 * overhead / t_in:.0f} %"
                  f" of in-process), of which Dask {1e3 * dask_only:6.2f} ms (variant on a"
                  f" worker {1e3 * on_workers:.2f} ms); CPU {1e3 * cpu:.2f} ms/variant ="
                  f" {1e3 * (cpu - cpu_in):+.2f} ms against in-process")
    finally:
        client.close()
        cluster.close()


def _rss_mb() -> float:
    import os
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _rss_over_variants(ctx, variants) -> None:
    import gc
    from grmtool.sweep.run import evaluate_variant
    evaluate_variant(ctx, variants[0])              # (a compiled engine's JIT, imports)
    gc.collect()
    first = _rss_mb()
    step = max(1, len(variants) // 10)
    tic = time.perf_counter()
    print(f"{'variants':>9} {'RSS (MB)':>9} {'growth (MB)':>12}")
    for i, v in enumerate(variants, 1):
        evaluate_variant(ctx, v)
        if i % step == 0 or i == len(variants):
            print(f"{i:>9} {_rss_mb():>9.1f} {_rss_mb() - first:>12.1f}", flush=True)
    print(f"{len(variants)} variants in {time.perf_counter() - tic:.1f} s")


if __name__ == "__main__":
    main()
