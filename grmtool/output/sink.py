"""Streaming an analysis folder: results arrive chunk by chunk (bounded memory) and go
straight to the tables; the summary is reduced on the way and the plots are drawn from a
thinned copy. The folder is staged beside the target and moved into place only when
complete (:func:`grmtool.output.tables.staged_folder`).

Tables are CSV (``%.10g``) or Parquet (float64, one row group per chunk; needs pyarrow).

Long runs (:class:`TableOptions`): ``tables`` names the tables written (default all),
``every`` writes every k-th sample of them (global sample index 0, k, 2k, …),
``precision="single"`` writes float32 values (CSV ``%.9g``, which round-trips float32;
the ``t`` column stays float64), ``summary_only`` writes no table. The summary (peaks,
RMS), the load spectra and the plots always see every sample at full precision; the
summary records what was written under ``"tables"``.

Its parts: :mod:`grmtool.output.tableoptions` (which tables), :mod:`grmtool.output.peaks`
(the summary's peaks and RMS), :mod:`grmtool.output.thinned` (the plots' thinned copy);
this module writes the tables and finishes the folder.
"""
from __future__ import annotations

import json
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from ..errors import OutputError
from .tables import MARKER, reducer_columns, staged_folder
from ..analysis.results import Results
from .peaks import Peaks, peak_specs
from .tableoptions import TABLES, TableOptions
from .thinned import PLOT_POINTS, Thinned

# the names of before the split (grmtool.output.sink was one module)
_Peaks, _peak_specs, _Thinned = Peaks, peak_specs, Thinned
__all__ = ["AnalysisSink", "TableOptions", "TABLES", "SUMMARY_GROUPS", "SPECTRA_QUEUE",
           "PLOT_POINTS", "Peaks", "Thinned", "write_analysis_files"]

SUMMARY_GROUPS = {"actuators": "actuators", "gears": "gears", "bearings": "bearings"}
#: chunks the reduction thread may hold besides the one being added (with spectra) (bounded memory; the
#: pipeline's buffer ring is sized from it: AnalysisSink.holds_chunks). 4 rather than 2:
#: the kernel and the reductions each take about a core, and a deeper queue lets one run
#: ahead while the other is slowed (10⁷ samples of paper-3dof, --summary-only: 9.2-9.6 s
#: against 9.6-9.9 s, peak memory 1.3 against 1.1 GB)
SPECTRA_QUEUE = 4


class AnalysisSink:
    """Write an analysis folder from chunks of :class:`Results`.

    with AnalysisSink(out, fmt="csv", plots=True, force=False) as sink:
        for chunk in ...: sink.add(chunk)
        sink.finish(extra_summary)

    A sink of the analysis pipeline (:mod:`grmtool.analysis.pipeline`): it copies what
    it keeps of a chunk, and its reduction thread (peaks, residuals, spectra) reads at
    most ``holds_chunks`` chunks after :meth:`add` returned, so the pipeline may reuse
    its output buffers. ``overlap=False``: every reduction inline (the same numbers).
    """

    def __init__(self, target: Path, *, fmt: str = "csv", plots: bool = True,
                 force: bool = False, stage: bool = True, tables: TableOptions | None = None,
                 spectra=None, overlap: bool = True):
        if fmt not in ("csv", "parquet"):
            raise OutputError(f"unknown format '{fmt}'; use csv or parquet", key="--format")
        if fmt == "parquet":
            try:
                import pyarrow  # noqa: F401
            except ImportError:
                raise OutputError("writing Parquet needs pyarrow: pip install 'grmtool[parquet]'",
                                  key="--format") from None
        self.target = Path(target)
        self.stage = stage          # False: write into ``target``, an existing folder
        self.fmt = fmt
        self.plots = plots
        self.force = force
        self._stack = ExitStack()
        self._writers: dict[str, object] = {}
        self._peaks = {g: Peaks() for g in SUMMARY_GROUPS}
        self._thin = Thinned()
        self._first: Results | None = None
        self._samples = 0
        self._t0 = self._t1 = 0.0
        self._res = {"power": 0.0, "power_rel_den": 0.0, "axial": 0.0, "inconsistent": None}
        self._timings: dict[str, float] = {}
        self.summary: dict | None = None
        self.tables = tables or TableOptions()
        self.spectra = spectra          # a grmtool.output.spectra.SpectraCollector, or None
        self._spectra_pool = None
        self._spectra_jobs: list = []
        self._hypot_ring: list[np.ndarray] = []
        self._hypot_next = -1
        self._friction = None           # friction: energy sums (see friction_summary)
        self.overlap = overlap          # False: every reduction inline (same numbers)
        self._plots_import = None       # the thread importing matplotlib (plots)

    @property
    def holds_chunks(self) -> int:
        """Chunks still read after :meth:`add` returned (the pipeline's buffer ring is
        one larger): those the reduction thread may hold, the one just added included
        (0 when every reduction runs inline)."""
        return self._queue() if self._deferring() else 0

    @property
    def background_threads(self) -> int:
        """Threads of its own this sink keeps busy while a run streams (the reduction
        thread: 1 when the reductions are deferred; the pipeline leaves it a core)."""
        return 1 if self._deferring() else 0

    def _deferring(self) -> bool:
        """Whether the reductions run in the background thread: with threads to spare and
        something worth it (spectra, or the peaks of a summary table not written)."""
        from ..dynamics.parallel import threads
        return (self.overlap and threads() > 1
                and (self.spectra is not None
                     or any(g not in self.tables.tables for g in SUMMARY_GROUPS)))

    def __enter__(self):
        if self.stage:
            self.folder = self._stack.enter_context(staged_folder(self.target, force=self.force))
        else:
            self.folder = self.target
        return self

    def __exit__(self, *exc):
        if self._spectra_pool is not None:
            self._spectra_pool.shutdown(wait=True, cancel_futures=True)
            self._spectra_pool = None
        for w in self._writers.values():
            try:
                w.close()
            except Exception:       # closing on an error path: the folder is discarded
                pass
        return self._stack.__exit__(*exc)

    def _hypot_buffer(self, specs: list, N: int) -> np.ndarray | None:
        """A (hypot specs, N) array for the √ columns of a chunk's peaks, from a ring of
        SPECTRA_QUEUE + 2 (the spectra may hold the last ones): reused memory."""
        n_h = sum(1 for s in specs if len(s) == 2)
        if not n_h:
            return None
        ring = self._hypot_ring
        if len(ring) < SPECTRA_QUEUE + 2:
            ring.append(np.empty((n_h, N)))
            return ring[-1]
        k = self._hypot_next = (self._hypot_next + 1) % len(ring)
        if ring[k].shape != (n_h, N):
            ring[k] = np.empty((n_h, N))
        return ring[k]

    # ---------------------------------------------------------------- tables
    def _write(self, name: str, t: np.ndarray, names: list[str], block: np.ndarray) -> None:
        """Append rows: ``block`` is (columns, samples) without t."""
        opts = self.tables
        if opts.every > 1:
            first = (-(self._samples - t.size)) % opts.every
            t, block = t[first::opts.every], block[:, first::opts.every]
            if t.size == 0:
                return
        single = opts.precision == "single"
        if single:
            block = block.astype(np.float32)
        if self.fmt == "csv":
            fh = self._writers.get(name)
            if fh is None:
                fh = open(self.folder / f"{name}.csv", "w", encoding="utf-8", newline="\n")
                fh.write(",".join(["t"] + names) + "\n")
                self._writers[name] = fh
            if single:
                fmt = "%.10g," + ",".join(["%.9g"] * block.shape[0])
                table = np.vstack([t[None, :], block.astype(np.float64)]).T
                np.savetxt(fh, table, fmt=fmt.split(","), delimiter=",")
            else:
                np.savetxt(fh, np.vstack([t[None, :], block]).T, delimiter=",", fmt="%.10g")
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq
            table = pa.table({"t": t, **{k: block[c] for c, k in enumerate(names)}})
            w = self._writers.get(name)
            if w is None:
                # no dictionary encoding: float load histories do not repeat, and trying
                # costs ten times the write itself
                w = pq.ParquetWriter(self.folder / f"{name}.parquet", table.schema,
                                     use_dictionary=False)
                self._writers[name] = w
            w.write_table(table)

    def add(self, r: Results) -> None:
        """Append one chunk (consecutive in time)."""
        if self.plots and self._first is not None and self._plots_import is None:
            from ..view.plots import preload_in_background   # a run of several chunks
            self._plots_import = preload_in_background()
        if self._first is None:
            self._first = r
            self._t0 = float(r.t[0]) if r.samples else 0.0
        self._samples += r.samples
        if r.samples:
            self._t1 = float(r.t[-1])
        bearing_cols = None
        later = []                      # summary tables not written: peaks in the reduction
        for name, builder in TABLES.items():
            write = name in self.tables.tables
            if not write:
                if name in self._peaks:
                    later.append((name, self._peaks[name]))
                continue
            cols = builder(r)
            if name == "bearings":
                bearing_cols = cols
            if not cols and name == "joints":
                continue
            names = list(cols)
            block = np.empty((len(names), r.samples))
            for c, y in enumerate(cols.values()):
                block[c] = y
            self._write(name, r.t, names, block)
            if name in self._peaks:
                self._peaks[name].add(r.t, names, block)
        self._add_reducers(r)
        for k, v in r.timings.items():
            self._timings[k] = self._timings.get(k, 0.0) + v
        if self.plots:
            self._thin.add(r)
        if r.friction is not None:
            from ..dynamics.friction import energy_sums
            self._friction = energy_sums(r, self._friction)
        self._reduce_add(r, later, bearing_cols)

    def _reduce(self, r: Results, later: list, bearing_cols) -> None:
        """The reductions of a chunk that need no table: the peaks of the summary tables
        not written (one compiled pass, no column built), the residuals and the load
        spectra. Run in order, one chunk after the other (in the reduction thread, or
        inline), so that the sums are the same whatever overlaps."""
        for name, peaks in later:
            names, specs = peak_specs(name, r)
            made = peaks.add_specs(r.t, names, specs, self._hypot_buffer(specs, r.samples))
            if name == "bearings":       # the spectra's bearing loads, as bearing_columns
                bearing_cols = {n: made[c] if c in made else
                                (np.abs(specs[c][0]) if n.endswith(".axial") else specs[c][0])
                                for c, n in enumerate(names)
                                if n.endswith((".radial", ".axial", ".tilt"))}
        res = self._res
        res["power"] = max(res["power"], float(np.abs(r.power_residual).max(initial=0)))
        res["power_rel_den"] = max(res["power_rel_den"],
                                   float(np.abs(r.motor_power.array).max(initial=0)))
        res["axial"] = max(res["axial"], float(np.abs(r.axial_residual).max(initial=0)))
        if r.inconsistent is not None:
            res["inconsistent"] = (res["inconsistent"] or 0) + int(r.inconsistent.sum())
        if self.spectra is not None:
            self.spectra.add(r, bearing_cols)

    def _add_reducers(self, r: Results) -> None:
        """reducers.csv (a mechanism with reducers only), written with actuators.csv, and
        the summary's "reducers" peaks."""
        cols = reducer_columns(r)
        if not cols:
            return
        names = list(cols)
        block = np.array(list(cols.values())).reshape(len(names), r.samples)
        if "actuators" in self.tables.tables:
            self._write("reducers", r.t, names, block)
        self._peaks.setdefault("reducers", Peaks()).add(r.t, names, block)

    def _queue(self) -> int:
        """Chunks the reduction thread may hold after :meth:`add` returned: SPECTRA_QUEUE
        with the spectra (they vary most), 1 for the peaks alone."""
        return SPECTRA_QUEUE if self.spectra is not None else 1

    def _reduce_add(self, r: Results, later: list, bearing_cols) -> None:
        """:meth:`_reduce` of a chunk, in a background thread when there are threads to
        spare (one worker, in order; its compiled passes release the GIL): the reductions
        of this chunk overlap the kernel of the next one and the reading of the one after."""
        if not self._deferring():
            self._reduce(r, later, bearing_cols)
            return
        if self._spectra_pool is None:
            from concurrent.futures import ThreadPoolExecutor
            self._spectra_pool = ThreadPoolExecutor(1, thread_name_prefix="grmtool-reduce")
        self._spectra_jobs.append(self._spectra_pool.submit(self._reduce, r, later, bearing_cols))
        while len(self._spectra_jobs) > self._queue():   # bounded memory
            self._spectra_jobs.pop(0).result()

    def _spectra_wait(self) -> None:
        for job in self._spectra_jobs:
            job.result()
        self._spectra_jobs = []
        if self._spectra_pool is not None:
            self._spectra_pool.shutdown()
            self._spectra_pool = None

    def finish(self, extra: dict | None = None, before_write=None) -> dict:
        """Write summary.json (and the plots); returns the summary. ``before_write(summary)``
        is called just before summary.json is written (e.g. to complete a profile)."""
        self._spectra_wait()
        r = self._first
        if r is None:
            raise OutputError("no samples to write", file=str(self.target))
        out = {
            "grmtool": {"kind": "analysis", "version": 1},
            "mechanism": r.mechanism.name,
            "method": r.method,
            "samples": self._samples,
            "duration": self._t1 - self._t0,
            "rates_derived": r.rates_derived,
            "format": self.fmt,
            "timings": {k: float(v) for k, v in self._timings.items()},
            "actuators": self._peaks["actuators"].result(),
            "gears": self._peaks["gears"].result(),
            "bearings": self._peaks["bearings"].result(),
            "residuals": {
                "power_residual": self._res["power"],
                "power_residual_relative": self._res["power"] / max(self._res["power_rel_den"], 1e-300),
                "axial_residual": self._res["axial"],
            },
            "units": {"torque": "N m", "speed": "rad/s", "power": "W", "force": "N",
                      "moment": "N m"},
        }
        if "reducers" in self._peaks:
            out["reducers"] = self._peaks["reducers"].result()
        if self._res["inconsistent"] is not None:
            out["residuals"]["sign_inconsistent_samples"] = self._res["inconsistent"]
        out["tables"] = self.tables.record()
        if self._friction is not None:
            from ..dynamics.friction import friction_summary
            out["friction"] = friction_summary(r.mechanism, self._friction)
        if self.spectra is not None:
            out["spectra"] = self.spectra.write(self.folder)
        if extra:
            out.update(extra)
        if self._friction is not None and "warning" in out["friction"]["fixed_point"]:
            out["warnings"] = list(out.get("warnings", [])) + [
                out["friction"]["fixed_point"]["warning"]]
        if self.plots:
            from ..view.plots import AnalysisPlots
            if self._plots_import is not None:
                self._plots_import.join()     # no import under way at the fork
            thinned = self._thin.result()
            drawing = AnalysisPlots(thinned, self.folder)   # a child may draw some now
            out["plots"] = drawing.names
            if self._thin.stride > 1:
                out["plot_stride"] = self._thin.stride
            from ..view.reports import write_analysis_html
            try:
                out["pages"] = [write_analysis_html(thinned, out, self.folder)]
            except BaseException:
                drawing.cancel()
                raise
            drawing.wait()
        for w in self._writers.values():
            w.close()
        self._writers = {}
        if before_write is not None:
            before_write(out)
        (self.folder / MARKER).write_text(json.dumps(out, indent=2))
        self.summary = out
        return out


def write_analysis_files(r: Results, folder: Path, *, plots: bool = True,
                         extra_summary: dict | None = None) -> None:
    """The files of an analysis folder, written into an existing (already staged)
    ``folder``. (Here, not in output/tables.py, so that output/tables.py does not import this module
    back: sink -> output, one way.)"""
    with AnalysisSink(Path(folder), plots=plots, stage=False) as sink:
        sink.add(r)
        sink.finish(extra_summary)
