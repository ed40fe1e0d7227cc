"""Running a sweep's batches on a Dask cluster (:func:`connect`, :func:`run_on_dask`).

- The :class:`~grmtool.sweep.plan.Context` (the base mechanism's data, the trajectories,
  the metric names) is one future: a task whose argument is the pickled context and
  whose result every batch task takes. It goes to the cluster once, each worker fetches
  it once (from a peer) and keeps it; the trajectories are never re-sent per task. Unlike
  ``client.scatter`` data, it is recomputed if a worker that held the only copy dies.
- A batch that fails as a whole (a worker that died three times, a hook that raised) is
  reported and its variants are left for ``--resume``.
- Results stream back: the client writes one part file per completed batch as the
  futures complete, keeping a bounded number of batches in flight.
"""
from __future__ import annotations

import logging
import os
import pickle
import time
import warnings
from asyncio import CancelledError

from ..errors import SweepError
from .evaluate import auto_batch_size, batches_of, run_batch

#: Batches kept queued per worker thread (load balance vs. work lost on an interrupt).
IN_FLIGHT_PER_THREAD = 4
CONNECT_TIMEOUT = "10s"


def local_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                                 # pragma: no cover - not Linux
        return os.cpu_count() or 1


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


def run_on_dask(client, plan, folder, todo, batch_size, outcome, progress, stop_after,
                on_variant):
    """Run the batches of ``todo`` on ``client``'s cluster into ``folder``, recording in
    ``outcome`` (a :class:`~grmtool.sweep.run.SweepOutcome`); see :func:`grmtool.sweep.run.run_sweep`."""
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
