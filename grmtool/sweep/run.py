"""Running a sweep: one variant (:func:`evaluate_variant`), a batch of them
(:func:`run_batch`, the unit of work sent to a worker), and the orchestration
(:func:`run_sweep`) in this process or on a Dask cluster.

Work and data
-------------
- The :class:`~grmtool.sweep.plan.Context` (the base mechanism's data, the trajectories,
  the metric names) is one future: a task whose argument is the pickled context and
  whose result every batch task takes. It goes to the cluster once, each worker fetches
  it once (from a peer) and keeps it; the trajectories are never re-sent per task. Unlike
  ``client.scatter`` data, it is recomputed if a worker that held the only copy dies.
- A batch is a list of ``(id, values)``; a worker compiles each variant's mechanism once
  and runs it over every trajectory. A variant's cost is its compile plus its analyses.
- A variant whose mechanism is rejected (:class:`~grmtool.errors.GrmError`, e.g. teeth
  that no longer fit the contact point) is a row with status ``invalid`` and the error
  message; any other exception is status ``error`` (the exception's type and message).
  Neither stops the sweep. A batch that fails as a whole (a worker that died three
  times, a hook that raised) is reported and its variants are left for ``--resume``.
- Results stream back: the client writes one part file per completed batch as the
  futures complete, keeping a bounded number of batches in flight.

Randomness is in the variants' generation only (seeded); the analysis is deterministic.
"""
from __future__ import annotations

import logging
import math
import os
import pickle
import time
import warnings
from asyncio import CancelledError
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import GrmError, SweepError
from .plan import Context, MixtureInput, SweepPlan, motion_column
from .table import SweepFolder
from .variants import Variant, apply_values

#: Batches kept queued per worker thread (load balance vs. work lost on an interrupt).
IN_FLIGHT_PER_THREAD = 4
MAX_BATCH = 50
CONNECT_TIMEOUT = "10s"

_metric_cache: dict[tuple, list] = {}


def _metrics(names: tuple[str, ...]):
    from .metrics import resolve_metric
    if names not in _metric_cache:
        _metric_cache[names] = [resolve_metric(n) for n in names]
    return _metric_cache[names]


def evaluate_variant(ctx: Context, variant: Variant) -> dict:
    """One row of the table: the variant's id, parameter values, metrics, status
    (``ok``/``invalid``/``error``), error message and run time [s]."""
    from ..analysis import analyze
    from ..model.compile import compile_mechanism
    from ..schema import parse_spec
    from .metrics import accumulate
    tic = time.perf_counter()
    row = {"variant": variant.id, **variant.values}
    metrics: dict[str, float] = {}
    nullable: set[str] = set()
    status, error = "ok", None
    try:
        if variant.error is not None:
            raise SweepError(variant.error)
        data = apply_values(ctx.base, ctx.paths, variant.values)
        mech = compile_mechanism(parse_spec(data, ctx.lines, ctx.mech_file), ctx.lines,
                                 ctx.mech_file)
        for _, traj in ctx.trajectories:
            if isinstance(traj, MixtureInput):
                _mixture_metrics(ctx, mech, traj, metrics, nullable)
                continue
            res = analyze(mech, traj, method=ctx.method, engine=_variant_engine(ctx.engine, mech))
            for metric in _metrics(ctx.metrics):
                values = metric.compute(res)
                if metric.nullable:
                    nullable.update(values)
                accumulate(metrics, metric, values)
        missing = [c for c in ctx.metric_columns if c not in metrics]
        bad = [c for c in ctx.metric_columns if c in metrics and not math.isfinite(metrics[c])
               and not (c in nullable and metrics[c] != metrics[c])]
        if missing:
            raise RuntimeError(f"the metrics gave no value for {', '.join(missing[:3])}")
        if bad:
            raise FloatingPointError(f"non-finite {', '.join(bad[:3])}")
    except GrmError as exc:
        status, error = "invalid", str(_located_in_base(exc, ctx))
    except Exception as exc:                               # recorded, never fatal
        status, error = "error", f"{type(exc).__name__}: {exc}"
    ok = status == "ok"
    for c in ctx.metric_columns:
        v = metrics.get(c) if ok else None
        row[c] = None if v is None or v != v else v       # NaN (not rated): an empty cell
    row.update(status=status, error=error, seconds=time.perf_counter() - tic)
    return row


def _mixture_metrics(ctx: Context, mech, mix: MixtureInput, metrics: dict,
                     nullable: set) -> None:
    """A duty-cycle file's metrics: per motion (columns ``<column>.<motion>``) and over
    the mixture (by each metric's ``mixture`` rule), folded into ``metrics``."""
    from ..analysis import analyze
    from ..trajectory.mixture import mixture_results
    from .metrics import accumulate, mixture_values
    engine = _variant_engine(ctx.engine, mech)
    parts = {m.name: analyze(mech, t, method=ctx.method, engine=engine)
             for m, t in zip(mix.motions, mix.trajectories)}
    shares = [m.share for m in mix.motions]
    joined = []

    def equivalent_cycle():
        if not joined:
            joined.append(mixture_results(mech, list(mix.motions), lambda m: parts[m.name])[0])
        return joined[0]
    for metric in _metrics(ctx.metrics):
        per = [metric.compute(parts[m.name]) for m in mix.motions]
        values = mixture_values(metric, per, shares, equivalent_cycle)
        for m, v in zip(mix.motions, per):
            named = {motion_column(c, m.name): x for c, x in v.items()}
            if metric.nullable:
                nullable.update(named)
            accumulate(metrics, metric, named)
        if metric.nullable:
            nullable.update(values)
        accumulate(metrics, metric, values)


def _located_in_base(exc: GrmError, ctx: Context) -> GrmError:
    """Drop a line number that is not the line of the key at fault (a key the variant
    added to the base mechanism has no line there; the loader falls back to a parent)."""
    from .keypath import parse_path
    if exc.line is None or exc.file != ctx.mech_file or not exc.key:
        return exc
    try:
        path = parse_path(exc.key)
    except ValueError:
        return exc
    while path and path not in ctx.lines.lines:
        path = path[:-1]
    if len(path) >= 2:                       # the key itself, or its gear/link/... entry
        return exc
    return type(exc)(exc.message, file=exc.file, key=exc.key)


def sweep_engine(engine: str, samples: int, mech=None) -> str:
    """The engine a sweep runs: ``engine`` itself, or for "auto" the topology kernel
    ("compiled": one compile serves every variant of the base mechanism's topology, see
    grmtool.dynamics.fast) when the sweep's ``samples`` (variants to run x samples of the
    trajectories) pay its compile back or the base mechanism ``mech``'s is already
    cached, else the numpy reference (a small sweep waits on no compile)."""
    if engine != "auto":
        return engine
    from ..analysis import generic_worth_it
    from ..dynamics.fast import HAVE_NUMBA
    return "compiled" if HAVE_NUMBA and generic_worth_it(samples, mech) else "numpy"


def without_friction(plan: "SweepPlan") -> "SweepPlan":
    """The plan with every friction key left out of the base mechanism (``--no-friction``);
    its fingerprint says so, so a folder of the lossy sweep is not resumed by it."""
    import copy
    base = copy.deepcopy(plan.context.base)
    for g in (base.get("gears") or {}).values():
        if isinstance(g, dict):
            g.pop("friction", None)
            g.pop("efficiency", None)
    for j in (base.get("joints") or {}).values():
        if isinstance(j, dict) and isinstance(j.get("bearing"), dict):
            j["bearing"].pop("friction", None)
    for a in (base.get("actuators") or {}).values():
        if isinstance(a, dict):
            a.pop("friction", None)
    base.pop("friction_speed_scale", None)
    return replace(plan, context=replace(plan.context, base=base),
                   mechanism=plan.mechanism.without_friction(),
                   fingerprint=plan.fingerprint + ":no-friction")


def _variant_engine(engine: str, mech=None) -> str:
    """The inverse-dynamics engine of a variant: "auto" is the topology kernel in a sweep,
    since every variant is a new mechanism, for which a generated kernel would first be
    compiled (seconds), while the variants of one topology share one kernel."""
    if engine != "auto":
        return engine
    from ..dynamics.fast import HAVE_NUMBA
    return "compiled" if HAVE_NUMBA else "numpy"


def run_batch(ctx: Context, batch: list[Variant],
              on_variant: Callable[[int], None] | None = None) -> list[dict]:
    """The rows of a batch of variants (the task run on a worker). ``on_variant(id)`` is
    called before each variant, outside the per-variant error handling: a test hook that
    may raise (the batch fails) or end the process (the worker dies)."""
    rows = []
    for v in batch:
        if on_variant is not None:
            on_variant(v.id)
        rows.append(evaluate_variant(ctx, v))
    return rows


def run_in_process(plan: SweepPlan, variants: list[Variant] | None = None,
                   engine: str = "auto") -> list[dict]:
    """Every row, one variant at a time in this process (the reference for the Dask run)."""
    ctx = with_engine(plan.context, engine)
    return [evaluate_variant(ctx, v) for v in (plan.variants if variants is None else variants)]


def with_engine(ctx: Context, engine: str) -> Context:
    from ..dynamics import ENGINES
    if engine not in ENGINES:
        raise ValueError(f"unknown engine {engine!r}; use {', '.join(ENGINES[:-1])} or {ENGINES[-1]}")
    return ctx if engine == ctx.engine else replace(ctx, engine=engine)


def batches_of(variants: list[Variant], size: int) -> list[list[Variant]]:
    return [variants[i:i + size] for i in range(0, len(variants), size)]


def auto_batch_size(n: int, threads: int) -> int:
    """About 8 batches per worker thread, at most :data:`MAX_BATCH` variants each."""
    return max(1, min(MAX_BATCH, math.ceil(n / (8 * max(threads, 1)))))


def local_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                                 # pragma: no cover - not Linux
        return os.cpu_count() or 1


@dataclass
class SweepOutcome:
    """What a run did: ``rows`` is the whole table so far (this run and earlier ones)."""

    total: int
    skipped: int                      # already in the folder (--resume)
    ran: int                          # variants run now
    rows: list[dict]
    folder: SweepFolder | None
    failed: list[tuple[list[int], str]] = field(default_factory=list)
    interrupted: bool = False
    seconds: float = 0.0              # wall time of the runs (not planning, not cluster start)
    workers: str = ""

    @property
    def complete(self) -> bool:
        return len(self.rows) == self.total


def _import_dask():
    try:
        import distributed
    except ImportError:
        raise SweepError("grmtool sweep runs on Dask, which is not installed: pip install"
                         " 'grmtool[sweep]' (or --workers 0 to run in this process)") from None
    return distributed


def _unpickle(data: bytes):
    return pickle.loads(data)


def _grmtool_version() -> str:
    import grmtool
    return grmtool.__version__


def connect(scheduler: str | None, workers: int | None):
    """(client, cluster or None): an existing cluster at ``scheduler``, else a
    LocalCluster of ``workers`` single-threaded processes on 127.0.0.1, no dashboard."""
    distributed = _import_dask()
    if scheduler is not None:
        try:
            client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler} ({exc})") from None
        try:
            versions = client.run(_grmtool_version)
        except Exception as exc:
            client.close()
            raise SweepError(f"the workers of {scheduler} cannot run grmtool ({exc}); install"
                             " grmtool (the same version) on every worker") from None
        import grmtool
        wrong = sorted({v for v in versions.values() if v != grmtool.__version__})
        if wrong:
            client.close()
            raise SweepError(f"the workers of {scheduler} run grmtool {', '.join(wrong)}, this is"
                             f" {grmtool.__version__}; install the same version on every worker")
        return client, None
    n = workers or local_workers()
    cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None,
                                       silence_logs=logging.CRITICAL,
                                       preload=["grmtool.sweep._worker"])
    return distributed.Client(cluster), cluster


def _threads(client) -> int:
    try:
        return sum(client.nthreads().values())
    except Exception:                                      # pragma: no cover - defensive
        return 1


def run_sweep(plan: SweepPlan, out: str | Path, *, scheduler: str | None = None,
              client=None, workers: int | None = None, batch_size: int | None = None,
              fmt: str | None = None, resume: bool = False, force: bool = False,
              progress: Callable[[int, int], None] | None = None,
              stop_after: int | None = None,
              on_variant: Callable[[int], None] | None = None,
              engine: str = "auto") -> SweepOutcome:
    """Run the plan's variants not yet in ``out`` and write one part per batch.

    Where: ``client`` (a ``distributed.Client``, left open), else ``scheduler`` (the
    address of a running cluster), else ``workers == 0`` in this process, else a
    LocalCluster of ``workers`` (default: one per CPU) processes.
    ``progress(done, total)`` after each batch; ``stop_after``: stop after that many
    batches of this run (a simulated interruption); ``on_variant``: see :func:`run_batch`;
    ``engine``: the inverse-dynamics engine of every variant (``"auto"``: as
    :func:`grmtool.analyze`; ``"numpy"`` avoids the compiled kernel's per-process JIT).
    """
    plan = replace(plan, context=with_engine(plan.context, engine))
    folder = SweepFolder.open(Path(out), fingerprint=plan.fingerprint, cols=plan.columns,
                              fmt=fmt, resume=resume, force=force, info=plan.info)
    done = set() if folder.fresh else folder.done_ids()
    todo = [v for v in plan.variants if v.id not in done]
    samples = len(todo) * sum(int(t.t.shape[0]) for _, t in plan.context.trajectories)
    chosen = sweep_engine(engine, samples, plan.mechanism)
    plan = replace(plan, context=with_engine(plan.context, chosen))
    outcome = SweepOutcome(total=plan.n, skipped=plan.n - len(todo), ran=0, rows=[],
                           folder=folder)
    if progress is not None:
        progress(outcome.skipped, plan.n)
    if todo:
        if client is None and scheduler is None and workers == 0:
            folder.prepare()
            _run_local(plan, folder, todo, batch_size, outcome, progress, stop_after, on_variant)
        else:
            own = client is None
            cluster = None
            if own:
                client, cluster = connect(scheduler, workers)
            try:
                folder.prepare()
                _run_dask(client, plan, folder, todo, batch_size, outcome, progress,
                          stop_after, on_variant)
            finally:
                if own:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    outcome.rows = folder.read_all()
    return outcome


def _run_local(plan, folder, todo, batch_size, outcome, progress, stop_after, on_variant):
    size = batch_size or auto_batch_size(len(todo), 1)
    outcome.workers = "this process"
    tic = time.perf_counter()
    done = outcome.skipped
    try:
        for k, batch in enumerate(batches_of(todo, size)):
            if stop_after is not None and k >= stop_after:
                outcome.interrupted = True
                break
            try:
                rows = run_batch(plan.context, batch, on_variant)
            except Exception as exc:
                outcome.failed.append(([v.id for v in batch], f"{type(exc).__name__}: {exc}"))
                continue
            folder.write_part(rows)
            outcome.ran += len(rows)
            done += len(rows)
            if progress is not None:
                progress(done, plan.n)
    finally:
        outcome.seconds = time.perf_counter() - tic


def _run_dask(client, plan, folder, todo, batch_size, outcome, progress, stop_after,
              on_variant):
    distributed = _import_dask()
    threads = _threads(client)
    outcome.workers = f"{threads} worker threads at {client.scheduler.address}"
    size = batch_size or auto_batch_size(len(todo), threads)
    pending = list(reversed(batches_of(todo, size)))      # pop() from the end: in id order
    tic = time.perf_counter()
    token = os.urandom(4).hex()
    # the context as one task whose result every batch takes: sent once, fetched once per
    # worker, and recomputed from its (pickled) argument if every copy is lost with its
    # workers -- unlike scattered data, which a killed worker can take with it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)       # "large object in task graph"
        ctx = client.submit(_unpickle, pickle.dumps(plan.context), pure=False,
                            key=f"grmtool-sweep-{token}-context")
    inflight: dict[str, tuple] = {}                        # key -> (future, batch)
    running = distributed.as_completed()

    def refill(window: int) -> None:
        while pending and len(inflight) < window:
            batch = pending.pop()
            fut = client.submit(run_batch, ctx, batch, on_variant, pure=False,
                                key=f"grmtool-sweep-{token}-{batch[0].id}")
            inflight[fut.key] = (fut, batch)
            running.add(fut)

    refill(max(2, IN_FLIGHT_PER_THREAD * threads))
    finished = 0
    done = outcome.skipped
    try:
        for fut in running:
            _, batch = inflight.pop(fut.key)
            try:
                # blocks while a result lost with its worker is recomputed; re-raises
                # what the batch raised, or KilledWorker after repeated worker deaths
                rows = fut.result()
            except (Exception, CancelledError) as exc:
                outcome.failed.append(([v.id for v in batch], f"{type(exc).__name__}: {exc}"))
            else:
                folder.write_part(rows)
                outcome.ran += len(rows)
                done += len(rows)
                finished += 1
                if progress is not None:
                    progress(done, plan.n)
            fut.release()
            if stop_after is not None and finished >= stop_after:
                outcome.interrupted = True
                break
            if finished % 16 == 0:                         # the cluster may grow or shrink
                threads = _threads(client) or threads
            refill(max(2, IN_FLIGHT_PER_THREAD * threads))
    finally:
        running.clear()
        if inflight:
            client.cancel([f for f, _ in inflight.values()])
        client.cancel([ctx])
        outcome.seconds = time.perf_counter() - tic


__all__ = ["evaluate_variant", "run_batch", "run_in_process", "run_sweep", "SweepOutcome",
           "connect", "auto_batch_size"]
