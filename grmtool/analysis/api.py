"""The public API of an analysis: a trajectory in memory into one
:class:`~grmtool.analysis.results.Results` (:func:`analyze`), a trajectory file into an analysis
folder (:func:`analyze_file`); both run the one chunked pipeline
(:mod:`grmtool.analysis.pipeline`)."""
from __future__ import annotations

import time

from ..model.mechanism import Mechanism
from .results import Results
from .engine import Engine, Method, check_engine
from ..model.fingerprint import file_fingerprint_or_none
from .pipeline import CHUNK_SAMPLES, array_chunks, collect, drive, file_chunks


def analyze(mech: Mechanism, traj, *, method: Method = "two-step",
            chunk: int = CHUNK_SAMPLES, progress=None, engine: Engine = "auto") -> Results:
    """Inverse dynamics over a :class:`~grmtool.trajectory.Trajectory`, in chunks of
    samples (bounded memory); ``progress(done, total)`` is called after each chunk."""
    N = traj.t.shape[0]
    res, _ = collect(mech, array_chunks(traj, chunk), method=method, engine=engine,
                     expected_samples=N,
                     progress=None if progress is None else (lambda done: progress(done, N)))
    return res


def _in_background(fn, *args):
    """A Future of ``fn(*args)`` run in a daemon thread (named "grmtool-…", so that the
    plots may still fork; a run that fails does not wait for it at exit)."""
    import threading
    from concurrent.futures import Future
    future = Future()

    def run():
        try:
            future.set_result(fn(*args))
        except BaseException as exc:        # handed to whoever asks for the result
            future.set_exception(exc)
    threading.Thread(target=run, name="grmtool-hash", daemon=True).start()
    return future


def analyze_file(mech: Mechanism, trajectory_path, out, *, fmt: str | None = None,
                 out_format: str = "csv", method: Method = "two-step", verify: bool = False,
                 plots: bool = True, force: bool = False, angle_unit: str = "rad",
                 space: str = "joints", chunk_rows: int | None = None, progress=None,
                 profile: bool = False, extra_summary: dict | None = None,
                 engine: Engine = "auto", expected_samples: int = 0, tables=None,
                 spectra: bool = False, stage: bool = True) -> dict:
    """Stream a trajectory file through the inverse dynamics into an analysis folder.

    Memory is bounded by the chunk size, whatever the trajectory's length. Returns the
    summary (also written as summary.json); with ``verify``, the other method runs on every
    chunk and the largest relative disagreement is recorded; with ``profile``, the time of
    each stage (load, compile/cache load, kinematics, step 1, step 2, write) is recorded
    under "profile". ``engine``: see :func:`inverse_dynamics`; "auto" decides by
    ``expected_samples`` (the file's, estimated) and the samples read so far.
    ``tables``: a :class:`grmtool.output.sink.TableOptions` (which tables, thinned, precision,
    summary only); ``spectra``: write the load spectra (:mod:`grmtool.output.spectra`);
    ``stage=False``: write into ``out``, an existing (already staged) folder.
    """
    from ..output.sink import AnalysisSink
    from ..output.spectra import SpectraCollector
    check_engine(method, engine)
    chunks = file_chunks(mech, trajectory_path, fmt=fmt, angle_unit=angle_unit, space=space,
                         chunk_rows=chunk_rows)
    collector = SpectraCollector(mech) if spectra else None
    # the trajectory file's hash for report --results (summary.json "fingerprint"),
    # taken in a thread beside the run's start (the kernel's cache load, the first
    # chunks) instead of after its end: ~0.4 s for the 10⁷ samples of a 0.4 GB file
    digest = None
    if mech.fingerprint is not None and "fingerprint" not in (extra_summary or {}):
        digest = _in_background(file_fingerprint_or_none, trajectory_path)
    with AnalysisSink(out, fmt=out_format, plots=plots, force=force, tables=tables,
                      spectra=collector, stage=stage) as sink:
        run = drive(mech, chunks, [sink], method=method, engine=engine,
                    expected_samples=expected_samples, progress=progress, warm=True,
                    profile=profile, verify=verify, overlap=True)
        extra = dict(extra_summary or {})
        extra["warnings"] = list(mech.warnings) + list(run.warnings)
        if mech.fingerprint is not None and "fingerprint" not in extra:  # report --results checks it
            from ..model.fingerprint import analysis_fingerprint
            extra["fingerprint"] = analysis_fingerprint(mech.fingerprint, trajectory_path, digest)
        if verify:
            other = "simultaneous" if method == "two-step" else "two-step"
            extra["verify"] = {"other_method": other, "disagreement": run.disagreement}
        prof = run.profile
        tic = time.perf_counter()

        def finish_write_time(summary: dict) -> None:   # just before summary.json is written
            prof["write"] += time.perf_counter() - tic
        if profile:
            extra["profile"] = prof
        summary = sink.finish(extra, before_write=finish_write_time if profile else None)
    return summary
