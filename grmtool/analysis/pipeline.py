"""The one chunked pipeline of every analysis: a source of trajectory chunks, one driver
that runs each chunk through the chosen engine into one
:class:`~grmtool.analysis.results.Results` (:func:`grmtool.analysis.solve.inverse_dynamics`,
which builds it by :func:`~grmtool.analysis.solve.build_results`), and a list of sinks
that each chunk's Results are handed to, in order.

    source (chunks)  ->  drive(): engine -> Results  ->  sinks (add each chunk)

Sources (iterators of :class:`~grmtool.trajectory.Trajectory` chunks):
:func:`array_chunks` (a trajectory in memory), :func:`file_chunks` (a CSV or Parquet
file, read chunk by chunk: :func:`grmtool.trajectory.stream.iter_trajectory`). A mixture
of motions (:mod:`grmtool.trajectory.mixture`) is one run of the pipeline per motion.

Sinks (anything with ``add(results)``): :class:`grmtool.output.sink.AnalysisSink` (the tables,
the summary's peaks and RMS, the load spectra and the plots of an analysis folder) and
:class:`Collector` (the chunks joined, for the Python API, ``report``'s sizing and the
sweep's metrics). A sink's ``holds_chunks`` says how many chunks it may still read after
``add`` returned (None: it keeps them all); when every sink holds a bounded number, the
driver reuses its output buffers from chunk to chunk (:class:`grmtool.dynamics.parallel.BufferRing`:
memory already mapped instead of new pages for every chunk).

Used by :func:`grmtool.analysis.analyze` (in memory), :func:`grmtool.analysis.analyze_file`
(``grmtool analyze``; mixtures: :func:`grmtool.trajectory.mixture.analyze_mixture`),
:func:`grmtool.sizing.run.run_report` (``grmtool report``) and the sweep
(:func:`grmtool.sweep.run.evaluate_variant`, through ``analyze``).
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field


from ..model.mechanism import Mechanism
from ..dynamics.parallel import BufferRing, prefetch, threads
from .results import Results, concatenate, disagreement
from ..trajectory.trajectory import Trajectory
from .engine import check_engine, pick_engine, run_compiled
from .profile import add_chunk_profile, new_profile
from .solve import inverse_dynamics

CHUNK_SAMPLES = 100_000


@contextmanager
def small_pages():
    """numpy's huge-page advice off while a run streams its chunks: with the kernel's
    transparent huge pages on ``madvise`` (as here), numpy advises huge pages for every
    array of 4 MB or more, and each fault of one then compacts and zeroes 2 MB in the
    kernel: 1.6 s of system time per 10⁶ samples of paper-3dof against 0.4 s with
    small pages (docs/performance.md). Memory layout only: no number changes. The
    setting is numpy's, process wide; the one before is restored after the run."""
    try:
        from numpy._core.multiarray import _set_madvise_hugepage
    except ImportError:                 # numpy 1.x
        try:
            from numpy.core.multiarray import _set_madvise_hugepage
        except ImportError:
            _set_madvise_hugepage = None
    if _set_madvise_hugepage is None:
        yield
        return
    before = _set_madvise_hugepage(False)
    try:
        yield
    finally:
        _set_madvise_hugepage(before)


@contextmanager
def arrow_system_pool():
    """pyarrow's allocations from the C library's malloc while a run streams its chunks:
    pyarrow's default pool (mimalloc or jemalloc) hands the memory of each decoded
    Parquet batch back to the system at once, and each new batch then faults its pages
    in anew, which is slow on a virtual machine: 10⁷ samples of paper-3dof read
    with 6.4 s of system time against 0.8 s from the system pool, and 0.55 against 0.23 s
    of CPU per 10⁶ samples for the reading (docs/performance.md). Memory only: no number
    changes. Process wide; the pool before is restored after the run (a buffer is always
    freed to the pool it came from). Without pyarrow: nothing to do."""
    try:
        import pyarrow as pa
    except ImportError:
        yield
        return
    before = pa.default_memory_pool()
    pa.set_memory_pool(pa.system_memory_pool())
    try:
        yield
    finally:
        pa.set_memory_pool(before)


# ------------------------------------------------------------------ sources
def array_chunks(traj: Trajectory, chunk: int = CHUNK_SAMPLES) -> Iterator[Trajectory]:
    """The chunks of a trajectory in memory: views of at most ``chunk`` samples."""
    N = traj.t.shape[0]
    for start in range(0, N, chunk):
        sl = slice(start, min(N, start + chunk))
        yield Trajectory(t=traj.t[sl], theta=traj.theta[sl], theta_d=traj.theta_d[sl],
                         theta_dd=traj.theta_dd[sl],
                         load_force=None if traj.load_force is None else traj.load_force[sl],
                         load_moment=None if traj.load_moment is None else traj.load_moment[sl],
                         rates_derived=traj.rates_derived, source=getattr(traj, "source", None))


def file_chunks(mech: Mechanism, path, *, fmt: str | None = None, angle_unit: str = "rad",
                space: str = "joints", chunk_rows: int | None = None) -> Iterator[Trajectory]:
    """The chunks of a trajectory file (CSV or Parquet) for ``mech``'s joints (or, with
    ``space="actuators"``, its actuators); the last chunk holds the file's warnings."""
    from ..trajectory.stream import CHUNK_ROWS, iter_trajectory
    return iter_trajectory(path, mech.primary_joint_names, fmt=fmt, angle_unit=angle_unit,
                           space=space, actuator_names=mech.actuator_names,
                           structure_matrix=mech.A, chunk_rows=chunk_rows or CHUNK_ROWS)


# ------------------------------------------------------------------ sinks
class Collector:
    """A sink that keeps every chunk; :meth:`result` joins them into one Results."""

    holds_chunks = None              # all of them: no buffer reuse

    def __init__(self):
        self.parts: list[Results] = []

    def add(self, r: Results) -> None:
        self.parts.append(r)

    def result(self) -> Results:
        return concatenate(self.parts)


def kernel_threads(sinks: Sequence) -> int | None:
    """The compiled kernel's threads in a run: every core but those the sinks keep busy
    in threads of their own (``background_threads``: an AnalysisSink's reduction thread),
    at least one; None (every core) when no sink has one. On two cores the kernel then
    runs on one while the reductions of the chunk before run on the other: with both
    cores for the kernel the driver waited for the reductions instead (a 10⁷-sample
    ``--summary-only`` run took 12.4–13 s against 10.4–10.9 s). The numbers are the
    same for any thread count."""
    busy = sum(getattr(s, "background_threads", 0) for s in sinks)
    return max(1, threads() - busy) if busy else None


def buffer_ring(sinks: Sequence) -> BufferRing | None:
    """Reused output buffers when every sink holds a bounded number of chunks after its
    ``add`` returned (the chunk just added included): one more buffer than the most any
    sink holds, for the chunk being computed."""
    holds = [getattr(s, "holds_chunks", None) for s in sinks]
    if not holds or any(h is None for h in holds):
        return None
    return BufferRing(max(holds) + 1)


# ------------------------------------------------------------------ the driver
def kernel_input(a):
    """A writable view of a :class:`Trajectory`'s read-only array when the memory under
    it is writable (a chunk the reader filled), else ``a``: the compiled kernels take
    C-contiguous writable float64 arrays (another type would be another compile) and
    copy any other (``grmtool.dynamics.kernels.as_input``); they only read their inputs,
    so the chunk is handed over without that copy. The Trajectory itself stays read-only."""
    if a is None or a.flags.writeable:
        return a
    v = a.view()
    try:
        v.flags.writeable = True
    except ValueError:                  # the memory itself is read-only: the kernel copies
        return a
    return v


@dataclass
class Run:
    """What a run of the pipeline reports besides what its sinks hold."""
    samples: int = 0
    warnings: tuple[str, ...] = ()      # the trajectory's (a file's last chunk holds them)
    profile: dict[str, float] = field(default_factory=new_profile)
    disagreement: dict[str, float] | None = None     # with verify: the worst of each


def drive(mech: Mechanism, chunks: Iterable[Trajectory], sinks: Sequence, *,
          method: str = "two-step", engine: str = "auto", expected_samples: int = 0,
          progress: Callable[[int], None] | None = None, warm: bool = False,
          profile: bool = False, verify: bool = False, overlap: bool = False) -> Run:
    """Run every chunk through the engine and hand its Results to each sink in turn.

    ``engine`` "auto" decides by ``expected_samples`` and the samples done so far
    (:func:`~grmtool.analysis.engine.pick_engine`). ``progress(done)`` after each chunk.
    ``warm``: compile (or load) a compiled kernel on one sample before the first chunk,
    a stage of its own in the profile. ``profile``: time each stage (load, compile/cache
    load, kinematics, step 1, step 2, write = the sinks). ``verify``: the other method
    runs on every chunk too and the largest relative disagreements are recorded.
    ``overlap``: read the next chunk in a background thread while this one is analysed
    (when there are threads to spare).
    """
    with small_pages(), arrow_system_pool():
        return _drive(mech, chunks, sinks, method=method, engine=engine,
                      expected_samples=expected_samples, progress=progress, warm=warm,
                      profile=profile, verify=verify, overlap=overlap)


def _drive(mech, chunks, sinks, *, method, engine, expected_samples, progress, warm,
           profile, verify, overlap) -> Run:
    check_engine(method, engine)
    other = "simultaneous" if method == "two-step" else "two-step"
    run = Run(disagreement={} if verify else None)
    prof = run.profile
    ring = buffer_ring(sinks)
    n_kernel = kernel_threads(sinks)
    it = iter(chunks)
    if overlap and threads() > 1:
        it = prefetch(it)
    warmed = not warm
    while True:
        tic = time.perf_counter()
        traj = next(it, None)
        prof["load"] += time.perf_counter() - tic
        if traj is None:
            break
        run.warnings = traj.warnings or run.warnings     # the last chunk: the whole file's
        n = traj.t.shape[0]
        run_samples = max(expected_samples, run.samples + n)
        lf, lm = traj.load_force, traj.load_moment
        chosen = pick_engine(mech, run_samples, lf is not None, lm is not None, engine, method)
        if chosen != "numpy" and not warmed:
            # compile (announced) or load the kernel on one sample: its own stage
            tic = time.perf_counter()
            run_compiled(mech, traj.theta[:1], traj.theta_d[:1], traj.theta_dd[:1],
                         None if lf is None else lf[:1], None if lm is None else lm[:1],
                         engine="auto" if engine == "auto" else chosen)
            prof["compile/cache load"] += time.perf_counter() - tic
            warmed = True
        tic = time.perf_counter()
        args = (traj.theta, traj.theta_d, traj.theta_dd, lf, lm)
        if chosen != "numpy":
            args = tuple(kernel_input(a) for a in args)
        r = inverse_dynamics(mech, *args[:3], t=traj.t,
                             load_force=args[3], load_moment=args[4], method=method,
                             rates_derived=traj.rates_derived, engine=engine,
                             run_samples=run_samples, buffers=ring, kernel_threads=n_kernel)
        elapsed = time.perf_counter() - tic
        if profile:
            add_chunk_profile(prof, mech, traj, r, elapsed, method, chosen)
        if verify:
            r2 = inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, t=traj.t,
                                  load_force=lf, load_moment=lm, method=other)
            worst = run.disagreement
            for k, v in disagreement(r, r2).items():
                worst[k] = max(worst.get(k, 0.0), v)
        tic = time.perf_counter()
        for sink in sinks:
            sink.add(r)
        prof["write"] += time.perf_counter() - tic
        run.samples += r.samples
        if progress is not None:
            progress(run.samples)
    return run


def collect(mech: Mechanism, chunks: Iterable[Trajectory], **options) -> tuple[Results, Run]:
    """The chunks' Results joined (every sample in memory) and the run's report."""
    sink = Collector()
    run = drive(mech, chunks, [sink], **options)
    return sink.result(), run
