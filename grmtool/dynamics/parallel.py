"""Every core: the mechanism's compiled kernel over a range of samples, split into one
contiguous part per thread.

The kernels are compiled with ``nogil=True``, so threads of one process run them at the
same time; each part writes its own columns of one shared (K, N) output array, so there
is nothing to join and no copy. Every sample is computed by the same machine code
whatever the split (no reduction crosses samples), so the results are the same, bit for
bit, for any number of threads (tests/unit/test_parallel.py).

- Threads: :func:`set_threads` (``--threads N``), else ``$GRMTOOL_THREADS``, else every
  core this process may run on (``os.sched_getaffinity``).
- A call of fewer than ``MIN_PART`` samples per thread runs on one thread.
- Both compiled kernels (generated and topology, see grmtool.dynamics.emit) run in
  threads, over the samples lo:hi of whole arrays; each thread first-touches its own
  part of a new output array. The threaded run itself is
  :func:`grmtool.analysis.engine.run_compiled_threads`: this module knows threads and
  buffers, not engines (it imports nothing of the analysis).
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..errors import GrmError

MIN_PART = 20_000
_state: dict = {"threads": None, "pool": None, "pool_size": 0}


def default_threads() -> int:
    env = os.environ.get("GRMTOOL_THREADS")
    if env:
        try:
            n = int(env)
        except ValueError:
            n = 0
        if n < 1:
            raise GrmError(f"GRMTOOL_THREADS must be a whole number >= 1, got {env!r}",
                           key="GRMTOOL_THREADS")
        return n
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                      # not Linux
        return max(1, os.cpu_count() or 1)


def threads() -> int:
    """The number of threads the kernels use."""
    return _state["threads"] or default_threads()


def set_threads(n: int | None) -> None:
    """Use ``n`` threads (None: the default again)."""
    if n is not None and (isinstance(n, bool) or int(n) != n or n < 1):
        raise GrmError(f"threads must be a whole number >= 1, got {n!r}", key="--threads")
    _state["threads"] = None if n is None else int(n)


def _pool(n: int) -> ThreadPoolExecutor:
    if _state["pool"] is None or _state["pool_size"] < n:
        if _state["pool"] is not None:
            _state["pool"].shutdown(wait=False)
        _state["pool"] = ThreadPoolExecutor(max_workers=n, thread_name_prefix="grmtool")
        _state["pool_size"] = n
    return _state["pool"]


def split(n_samples: int, parts: int) -> list[slice]:
    """``parts`` contiguous slices covering 0..n_samples, sizes differing by at most 1."""
    edges = np.linspace(0, n_samples, parts + 1).round().astype(int)
    return [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def run_split(fn, n_samples: int, n_threads: int | None = None) -> list:
    """``fn(slice)`` for each part of 0..n_samples, in threads; the results in order."""
    n = n_threads or threads()
    n = max(1, min(n, n_samples // MIN_PART))
    parts = split(n_samples, n)
    if len(parts) <= 1:
        return [fn(p) for p in parts]
    return list(_pool(len(parts)).map(fn, parts))


class BufferRing:
    """``size`` output buffers of the compiled kernels, handed out in turn: a stream of
    chunks reuses memory that is already mapped instead of faulting in new pages for
    every chunk. A buffer is overwritten ``size`` calls after it was handed out."""

    def __init__(self, size: int):
        self.size = size
        self.buffers: list = []
        self.next = 0

    def get(self, mech, N: int) -> dict:
        from . import generated
        if len(self.buffers) < self.size:
            self.buffers.append(generated.new_outputs(mech, N))
            return self.buffers[-1]
        k = self.next
        self.next = (k + 1) % self.size
        b = self.buffers[k]
        if b["_O"].shape[1] != N:
            b = self.buffers[k] = generated.new_outputs(mech, N)
        return b


#: chunks read ahead of the one being analysed: two, so that the reader, which shares
#: the cores with the kernel's threads and the reductions, can catch up after a stall
#: (with one, the driver of a 10⁷-sample run waited ~3.8 s in all for its next chunk)
PREFETCH_DEPTH = 2


def prefetch(iterator, depth: int = PREFETCH_DEPTH):
    """Yield the items of ``iterator``, reading the next ``depth`` ones in a background
    thread while the caller works on the current one (reading the chunks of a trajectory
    file overlaps the analysis of the ones before); the items come in order, and an
    error of the iterator is raised in order (after the items before it)."""
    it = iter(iterator)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="grmtool-read") as ex:
        # one worker: the next() calls run one after the other, in the order submitted
        futures = [ex.submit(next, it, _END) for _ in range(max(1, depth))]
        while True:
            item = futures.pop(0).result()
            if item is _END:
                for f in futures:
                    f.cancel()
                return
            futures.append(ex.submit(next, it, _END))
            yield item


_END = object()
