"""One variant of a sweep (:func:`evaluate_variant`: one row of the table) and a batch of
them (:func:`run_batch`, the unit of work sent to a worker).

A worker compiles each variant's mechanism once and runs it over every trajectory; a
variant's cost is its compile plus its analyses. A variant whose mechanism is rejected
(:class:`~grmtool.errors.GrmError`, e.g. teeth that no longer fit the contact point) is a
row with status ``invalid`` and the error message; any other exception is status
``error`` (the exception's type and message). Neither stops the sweep.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable

from ..errors import GrmError, SweepError
from .engine import variant_engine
from .plan import Context, MixtureInput, motion_column
from .variants import Variant, apply_values

MAX_BATCH = 50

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
            res = analyze(mech, traj, method=ctx.method, engine=variant_engine(ctx.engine, mech))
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
    engine = variant_engine(ctx.engine, mech)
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


def batches_of(variants: list[Variant], size: int) -> list[list[Variant]]:
    return [variants[i:i + size] for i in range(0, len(variants), size)]


def auto_batch_size(n: int, threads: int) -> int:
    """About 8 batches per worker thread, at most :data:`MAX_BATCH` variants each."""
    return max(1, min(MAX_BATCH, math.ceil(n / (8 * max(threads, 1)))))
