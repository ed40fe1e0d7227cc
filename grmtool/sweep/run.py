"""Running a sweep (:func:`run_sweep`): the variants not yet in the folder, in batches, in
this process or on a Dask cluster, one part file per batch.

The pieces: :mod:`~grmtool.sweep.evaluate` (one variant, one batch),
:mod:`~grmtool.sweep.engine` (the engine of the sweep and of a variant),
:mod:`~grmtool.sweep.dask_run` (the cluster and its driver), :mod:`~grmtool.sweep.no_friction`
(``--no-friction``). Randomness is in the variants' generation only (seeded); the analysis
is deterministic.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from .dask_run import connect, local_workers, run_on_dask
from .engine import sweep_engine, with_engine
from .evaluate import MAX_BATCH, auto_batch_size, batches_of, evaluate_variant, run_batch
from .no_friction import without_friction
from .plan import SweepPlan
from .table import SweepFolder
from .variants import Variant


def run_in_process(plan: SweepPlan, variants: list[Variant] | None = None,
                   engine: str = "auto") -> list[dict]:
    """Every row, one variant at a time in this process (the reference for the Dask run)."""
    ctx = with_engine(plan.context, engine)
    return [evaluate_variant(ctx, v) for v in (plan.variants if variants is None else variants)]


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
    from ..analysis.engine import kernels_model
    chosen = ("numpy" if engine == "auto" and not kernels_model(plan.mechanism)  # reducer efficiency
              else sweep_engine(engine, samples, plan.mechanism))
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
                run_on_dask(client, plan, folder, todo, batch_size, outcome, progress,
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


__all__ = ["evaluate_variant", "run_batch", "run_in_process", "run_sweep", "SweepOutcome",
           "connect", "auto_batch_size", "batches_of", "local_workers", "sweep_engine",
           "with_engine", "without_friction", "MAX_BATCH"]
