"""Every core: the mechanism's generated kernel over a range of samples, split into one
contiguous part per thread.

The kernels are compiled with ``nogil=True``, so threads of one process run them at the
same time; each part writes its own columns of one shared (K, N) output array, so there
is nothing to join and no copy. Every sample is computed by the same machine code
whatever the split (no reduction crosses samples), so the results are the same, bit for
bit, for any number of threads (tests/unit/test_parallel.py).

- Threads: :func:`set_threads` (``--threads N``), else ``$GRMTOOL_THREADS``, else every
  core this process may run on (``os.sched_getaffinity``).
- A call of fewer than ``MIN_PART`` samples per thread runs on one thread.
- Only the generated kernel runs in threads; the generic kernel (short runs, sweeps) and
  the fallback for angles beyond the generated kernel's trigonometry range run on one.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .errors import GrmError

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
    """``size`` output buffers of the generated kernel, handed out in turn: a stream of
    chunks reuses memory that is already mapped instead of faulting in new pages for
    every chunk. A buffer is overwritten ``size`` calls after it was handed out."""

    def __init__(self, size: int):
        self.size = size
        self.buffers: list = []
        self.next = 0

    def get(self, mech, N: int) -> dict:
        from .dynamics import generated
        if len(self.buffers) < self.size:
            self.buffers.append(generated.new_outputs(mech, N))
            return self.buffers[-1]
        k = self.next
        self.next = (k + 1) % self.size
        b = self.buffers[k]
        if b["_O"].shape[1] != N:
            b = self.buffers[k] = generated.new_outputs(mech, N)
        return b


def run_compiled_threads(mech, theta, theta_d, theta_dd, load_force=None, load_moment=None,
                         engine="auto", stop: int = 3, n_threads: int | None = None,
                         buffers: BufferRing | None = None) -> dict:
    """:func:`grmtool.analysis.run_compiled` with the generated kernel in threads (and its
    outputs in a buffer of ``buffers`` when given)."""
    from .analysis import compiled_kernel, run_compiled
    n = n_threads or threads()
    N = len(theta)
    has_lf, has_lm = load_force is not None, load_moment is not None
    generated_kernel = compiled_kernel(mech, N, has_lf, has_lm, engine) == "generated"
    if buffers is not None and generated_kernel and stop == 3 and N >= 2 * MIN_PART:
        n = max(n, 1)
    elif (n <= 1 or N < 2 * MIN_PART or stop != 3 or not generated_kernel):
        return run_compiled(mech, theta, theta_d, theta_dd, load_force, load_moment, engine,
                            stop=stop)
    from .dynamics import generated
    kernel = generated._load(generated._source(mech, has_lf, has_lm, stop))
    out = buffers.get(mech, N) if buffers is not None else generated.new_outputs(mech, N)
    O = out["_O"]
    th = np.ascontiguousarray(theta, dtype=np.float64)
    thd = np.ascontiguousarray(theta_d, dtype=np.float64)
    thdd = np.ascontiguousarray(theta_dd, dtype=np.float64)
    dummy = np.zeros((1, 3))
    lf = np.ascontiguousarray(load_force, dtype=np.float64) if has_lf else dummy
    lm = np.ascontiguousarray(load_moment, dtype=np.float64) if has_lm else dummy

    def args(sl):
        return (th[sl], thd[sl], thdd[sl], lf[sl] if has_lf else lf, lm[sl] if has_lm else lm,
                O[:, sl])
    # the first call compiles (or loads) the kernel for column slices of O, announced and
    # under the kernel cache's lock: here, on one sample, before the threads start
    over = kernel(*args(slice(0, 1)))
    over += sum(run_split(lambda sl: kernel(*args(sl)), N, n))
    if over:        # an angle beyond the generated kernel's range of sine and cosine
        from .analysis import _generic_worth_it
        from .dynamics.fast import two_step_fast
        if engine == "auto" and not _generic_worth_it(N):
            return None                  # "auto": the reference takes these samples
        return two_step_fast(mech, theta, theta_d, theta_dd, load_force, load_moment,
                             stop=stop)
    return out


def prefetch(iterator):
    """Yield the items of ``iterator``, reading the next one in a background thread while
    the caller works on the current one (reading a chunk of a trajectory file overlaps
    the analysis of the one before); an error of the iterator is raised in order."""
    it = iter(iterator)
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="grmtool-read") as ex:
        fut = ex.submit(next, it, _END)
        while True:
            item = fut.result()
            if item is _END:
                return
            fut = ex.submit(next, it, _END)
            yield item


_END = object()
