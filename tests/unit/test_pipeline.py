"""The one chunked pipeline (grmtool.analysis.pipeline) and the one trajectory reader
(grmtool.trajectory.stream): chunks give what one call gives, reused output buffers are
never overwritten while a sink still reads them, the whole-file reader is the chunks
joined, and the layers import one way."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grmtool import load_mechanism
from grmtool.analysis import analyze, analyze_file, inverse_dynamics
from grmtool.analysis.pipeline import Collector, array_chunks, buffer_ring, drive, file_chunks
from grmtool.errors import TrajectoryError
from grmtool.output.sink import SPECTRA_QUEUE
from grmtool.analysis.results import output_arrays
from grmtool.trajectory import read_trajectory_csv, write_trajectory_csv
from grmtool.trajectory.cycle import Dwell, Move, duty_cycle
from grmtool.trajectory.stream import iter_trajectory, read_trajectory

MECH_DIR = Path(__file__).resolve().parents[2] / "mechanisms"


@pytest.fixture(scope="module")
def mech():
    return load_mechanism(MECH_DIR / "paper-3dof.yaml")


def _cycle(rate_hz=2_000, repeat=2):
    return duty_cycle([0, 0, 0], [Move([1.0, 0.5, -0.3], 0.9), Dwell(0.1)],
                      return_to_start=True, return_duration=0.9, repeat=repeat, rate_hz=rate_hz)


def _same(a, b):
    for k, v in output_arrays(a).items():
        assert np.array_equal(v, output_arrays(b)[k]), k
    assert np.array_equal(a.t, b.t)


def test_chunks_in_memory_equal_one_call(mech):
    """analyze (chunks of 1000 through the driver into a Collector) gives the numbers of
    one inverse_dynamics call over every sample, bit for bit (numpy engine)."""
    tr = _cycle()
    whole = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t, engine="numpy")
    seen = []
    got = analyze(mech, tr, chunk=1000, engine="numpy",
                  progress=lambda done, total: seen.append((done, total)))
    _same(got, whole)
    assert seen[-1] == (tr.t.size, tr.t.size) and len(seen) == -(-tr.t.size // 1000)


def test_every_sink_gets_every_chunk_in_order(mech):
    tr = _cycle()
    a, b = Collector(), Collector()
    run = drive(mech, array_chunks(tr, 1500), [a, b], engine="numpy", verify=True,
                profile=True)
    assert run.samples == tr.t.size
    assert [p.samples for p in a.parts] == [p.samples for p in b.parts]
    assert all(p is q for p, q in zip(a.parts, b.parts))
    assert np.array_equal(a.result().t, tr.t)
    assert set(run.disagreement) and max(run.disagreement.values()) < 1e-9
    assert run.profile["kinematics"] > 0 and run.profile["write"] >= 0


def test_buffer_ring_only_when_no_sink_keeps_chunks():
    class Holds:
        def __init__(self, h):
            self.holds_chunks = h
    assert buffer_ring([Collector()]) is None
    assert buffer_ring([Holds(0), Collector()]) is None
    assert buffer_ring([object()]) is None            # a sink that says nothing keeps all
    assert buffer_ring([Holds(0)]).size == 1
    assert buffer_ring([Holds(2), Holds(0)]).size == 3


class _Holding:
    """A sink that reads each chunk again ``holds_chunks - 1`` chunks later and checks
    that its numbers are unchanged (the driver must not have reused its buffer)."""

    def __init__(self, h):
        self.holds_chunks = h
        self.held: list = []
        self.reused = set()

    def add(self, r):
        for old, copy in self.held:
            for k, v in output_arrays(old).items():
                assert np.array_equal(v, copy[k]), k
        self.held.append((r, {k: v.copy() for k, v in output_arrays(r).items()}))
        self.reused.add(id(r.tangential.array.base))
        self.held = self.held[-self.holds_chunks:] if self.holds_chunks else []


@pytest.mark.slow
@pytest.mark.parametrize("h", [0, 2])
def test_reused_buffers_are_not_overwritten_while_held(mech, h):
    """With the generated kernel the driver reuses holds + 1 output buffers; a chunk a
    sink still holds keeps its numbers, and the results equal one call's."""
    pytest.importorskip("numba")
    tr = _cycle(rate_hz=20_000, repeat=5)
    n = 41_000                                   # >= 2 * parallel.MIN_PART: the ring is used
    assert tr.t.size > 4 * n
    sink, col = _Holding(h), Collector()
    drive(mech, array_chunks(tr, n), [sink], engine="generated")
    drive(mech, array_chunks(tr, n), [col], engine="generated")
    assert len(sink.reused) <= h + 2              # ring buffers (+ the short last chunk)
    whole = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t,
                             engine="generated")
    _same(col.result(), whole)


def _write_missing_rates(tmp_path, tr, mech) -> Path:
    """A CSV file of positions only (the rates are derived by spline)."""
    path = tmp_path / "pos.csv"
    names = mech.primary_joint_names
    cols = np.column_stack([tr.t, tr.theta])
    path.write_text(",".join(["t", *names]) + "\n"
                    + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in cols))
    return path


def test_whole_file_reader_is_the_chunks_joined(tmp_path, mech):
    """read_trajectory_csv reads in one chunk (one global spline); the chunks of 300
    rows joined give the same positions and loads exactly and the spline rates to
    round-off; both name the rates they derived."""
    tr = _cycle(rate_hz=500)
    path = _write_missing_rates(tmp_path, tr, mech)
    whole = read_trajectory_csv(path, mech.primary_joint_names)
    one = list(iter_trajectory(path, mech.primary_joint_names, chunk_rows=None))
    assert len(one) == 1
    for k in ("t", "theta", "theta_d", "theta_dd"):
        assert np.array_equal(getattr(whole, k), getattr(one[0], k)), k
    joined = read_trajectory(path, mech.primary_joint_names, chunk_rows=300)
    assert len(list(iter_trajectory(path, mech.primary_joint_names, chunk_rows=300))) > 2
    assert np.array_equal(joined.t, whole.t) and np.array_equal(joined.theta, whole.theta)
    for k in ("theta_d", "theta_dd"):
        scale = np.abs(getattr(whole, k)).max()
        assert np.abs(getattr(joined, k) - getattr(whole, k)).max() <= 1e-12 * scale, k
    assert whole.rates_derived and joined.rates_derived
    assert whole.derived == joined.derived == tuple(
        c + s for c in mech.primary_joint_names for s in ("_d", "_dd"))


def test_whole_file_reader_round_trips(tmp_path, mech):
    tr = _cycle(rate_hz=300)
    path = tmp_path / "full.csv"
    write_trajectory_csv(tr, path, mech.primary_joint_names)
    back = read_trajectory_csv(path, mech.primary_joint_names)
    for k in ("t", "theta", "theta_d", "theta_dd"):
        assert np.array_equal(getattr(back, k), getattr(tr, k)), k
    assert not back.rates_derived and back.derived == ()


@pytest.mark.parametrize("body, line, match", [
    ("0,0,0,0\n0.1,0,0,0\n0.1,0,0,0\n0.3,0,0,0\n", 4, "repeats the previous t = 0.1;"),
    ("0,0,0,0\n\n0.1,0,0,0\n", 3, "blank line between data rows"),
    ("0,0,0,0\n0.1,0,x,0\n", 3, "'x' is not a number"),
])
def test_whole_and_chunked_give_one_error(tmp_path, mech, body, line, match):
    """One reader: the file read whole and streamed fail with the same message and line."""
    path = tmp_path / "bad.csv"
    path.write_text("t," + ",".join(mech.primary_joint_names) + "\n" + body)
    errors = []
    for read in (lambda: read_trajectory_csv(path, mech.primary_joint_names),
                 lambda: list(file_chunks(mech, path, chunk_rows=64))):
        with pytest.raises(TrajectoryError) as info:
            read()
        errors.append(str(info.value))
    assert errors[0] == errors[1]
    assert info.value.line == line and match in info.value.message


def test_summary_json_is_written_once_with_the_profile(tmp_path, mech, monkeypatch):
    """analyze_file --profile: summary.json is written once, complete, and equals the
    returned summary (profile included)."""
    tr = _cycle(rate_hz=500)
    path = tmp_path / "c.csv"
    write_trajectory_csv(tr, path, mech.primary_joint_names)
    writes = []
    original = Path.write_text

    def spy(self, *args, **kwargs):
        if self.name == "summary.json":
            writes.append(self)
        return original(self, *args, **kwargs)
    monkeypatch.setattr(Path, "write_text", spy)
    s = analyze_file(mech, path, tmp_path / "out", plots=False, profile=True, engine="numpy")
    assert len(writes) == 1
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == s
    assert set(s["profile"]) == {"load", "compile/cache load", "kinematics", "step 1",
                                 "step 2", "write"}
    assert s["profile"]["write"] > 0


def test_layers_import_one_way():
    """grmtool.dynamics.parallel imports nothing of the analysis (no analysis <-> parallel circle),
    and the analysis package imports no numba until a compiled engine runs."""
    code = ("import sys, grmtool.dynamics.parallel; assert 'grmtool.analysis' not in sys.modules;"
            " import grmtool.analysis; assert 'numba' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_every_command_runs_the_one_driver(tmp_path, monkeypatch):
    """analyze (API), analyze_file (`grmtool analyze`), run_report (`grmtool report`) and
    a sweep's variant all go through pipeline.drive: no chunk loop of their own."""
    from grmtool.analysis import api, pipeline
    from grmtool.sizing.run import run_report
    from grmtool.sweep.plan import plan_sweep
    from grmtool.sweep.run import run_in_process
    calls = []
    real = pipeline.drive

    def counting(*args, **kwargs):
        calls.append(kwargs.get("method", "two-step"))
        return real(*args, **kwargs)
    monkeypatch.setattr(pipeline, "drive", counting)
    monkeypatch.setattr(api, "drive", counting)
    mech = load_mechanism(MECH_DIR / "spur-1dof.yaml")
    traj = MECH_DIR / "spur-1dof-swing.csv"
    analyze(mech, read_trajectory_csv(traj, mech.primary_joint_names), engine="numpy")
    assert len(calls) == 1
    analyze_file(mech, traj, tmp_path / "a", plots=False, engine="numpy")
    assert len(calls) == 2
    run_report(MECH_DIR / "paper-3dof-sized.yaml", MECH_DIR / "paper-3dof-reach.csv",
               out=tmp_path / "r", plots=False, engine="numpy")
    assert len(calls) == 3
    plan = plan_sweep(MECH_DIR / "paper-3dof-sweep.yaml")
    rows = run_in_process(plan, plan.variants[:2], engine="numpy")
    assert [r["status"] for r in rows] == ["ok", "ok"] and len(calls) == 5


def _imports(path: Path, package: str) -> set[str]:
    import ast
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out.add(target)
            out.update(f"{target}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_no_import_circle_in_the_pipeline_layers():
    """The analysis package, the trajectory readers and grmtool.dynamics.parallel import one way
    (at module level or inside functions): each module's imports among them reach no
    module that imports it back."""
    root = Path(__file__).resolve().parents[2]
    files = [*(root / "grmtool" / "analysis").glob("*.py"),
             *(root / "grmtool" / "trajectory").glob("*.py"), root / "grmtool" / "dynamics/parallel.py"]
    names = {}
    for f in files:
        parts = list(f.relative_to(root).with_suffix("").parts)
        names[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    graph = {}
    for name, f in names.items():
        package = name if f.name == "__init__.py" else name.rsplit(".", 1)[0]
        graph[name] = {t for t in _imports(f, package) if t in names and t != name
                       and not (f.name == "__init__.py" and t.startswith(name + "."))}

    def reaches(a, b, seen=()):
        return any(n == b or (n not in seen and reaches(n, b, seen + (n,))) for n in graph[a])
    circles = sorted((a, b) for a in graph for b in graph[a] if reaches(b, a))
    assert not circles, circles
    assert graph["grmtool.dynamics.parallel"].isdisjoint(m for m in names if m.startswith("grmtool.analysis"))


@pytest.mark.slow                    # compiles the streamed reductions
@pytest.mark.parametrize("spectra", [True, False])
def test_overlapped_reductions_write_the_same_files(tmp_path, mech, spectra):
    """The summary's peaks, residuals and spectra of chunk k run in a background thread
    while the kernel computes chunk k+1 (AnalysisSink's reduction thread, its buffer ring
    one larger): summary.json (but its timings) and every spectrum file are byte for byte
    those of every reduction inline, on 1 and 2 threads. Chunks of 60 000 samples take
    the compiled peaks pass (over 50 000)."""
    from grmtool.dynamics.parallel import set_threads
    from grmtool.output.sink import AnalysisSink, TableOptions
    from grmtool.output.spectra import SpectraCollector
    from grmtool.trajectory.motion import write_trajectory
    tr = _cycle(rate_hz=20_000, repeat=9)
    assert tr.t.size > 5 * 60_000
    path = tmp_path / "c.parquet"
    write_trajectory(tr, path, mech.primary_joint_names)
    outs = {}
    for threads in (1, 2):
        for overlap in (False, True):
            set_threads(threads)
            out = tmp_path / f"o{threads}{overlap}"
            try:
                with AnalysisSink(out, fmt="csv", plots=False, overlap=overlap,
                                  tables=TableOptions(summary_only=True),
                                  spectra=SpectraCollector(mech) if spectra else None) as sink:
                    assert sink.holds_chunks == ((SPECTRA_QUEUE if spectra else 1)
                                                 if overlap and threads > 1 else 0)
                    drive(mech, file_chunks(mech, path, chunk_rows=60_000), [sink],
                          engine="generated", expected_samples=tr.t.size, warm=True,
                          overlap=True)
                    summary = sink.finish()
            finally:
                set_threads(None)
            summary.pop("timings")
            files = {p.name: p.read_bytes() for p in sorted(out.iterdir())
                     if p.name != "summary.json"}
            outs[threads, overlap] = (json.dumps(summary, sort_keys=True), files)
    first = outs[1, False]
    for key, (s, files) in outs.items():
        assert s == first[0], key
        assert files == first[1], key
    summary = json.loads(first[0])
    assert summary["samples"] == tr.t.size and summary["bearings"] and summary["actuators"]
    if spectra:
        assert first[1], "no spectrum files written"


def test_small_pages_only_while_a_run_streams(mech):
    """drive() turns numpy's huge-page advice off for the run (small_pages) and restores
    the caller's setting after it, also when a run fails."""
    from numpy._core.multiarray import _set_madvise_hugepage
    from grmtool.analysis.pipeline import small_pages
    seen = []

    class Probe:
        holds_chunks = 0

        def add(self, r):
            now = _set_madvise_hugepage(False)      # returns the setting in force
            _set_madvise_hugepage(now)
            seen.append(now)
    original = _set_madvise_hugepage(True)
    _set_madvise_hugepage(original)
    for caller in (True, False):
        _set_madvise_hugepage(caller)
        try:
            drive(mech, array_chunks(_cycle(), 2_000), [Probe()])
            assert _set_madvise_hugepage(caller) is caller
            with pytest.raises(RuntimeError):
                with small_pages():
                    raise RuntimeError("a failed run")
            assert _set_madvise_hugepage(caller) is caller
        finally:
            _set_madvise_hugepage(original)
    assert seen and not any(seen)


def test_arrow_system_pool_only_while_a_run_streams(tmp_path, mech):
    """drive() reads a Parquet file with pyarrow's system pool (arrow_system_pool) and
    restores the caller's pool after it, also when a run fails."""
    pa = pytest.importorskip("pyarrow")
    from grmtool.analysis.pipeline import arrow_system_pool, file_chunks
    import pyarrow.parquet as pq
    tr = _cycle()
    cols = {"t": tr.t}
    for j, name in enumerate(mech.primary_joint_names):
        cols[name], cols[name + "_d"], cols[name + "_dd"] = (tr.theta[:, j], tr.theta_d[:, j],
                                                             tr.theta_dd[:, j])
    path = tmp_path / "traj.parquet"
    pq.write_table(pa.table(cols), path)
    seen = []

    class Probe:
        holds_chunks = 0

        def add(self, r):
            seen.append(pa.default_memory_pool().backend_name)
    caller = pa.default_memory_pool()
    drive(mech, file_chunks(mech, path), [Probe()])
    assert seen and set(seen) == {pa.system_memory_pool().backend_name}
    assert pa.default_memory_pool().backend_name == caller.backend_name
    with pytest.raises(RuntimeError):
        with arrow_system_pool():
            raise RuntimeError("a failed run")
    assert pa.default_memory_pool().backend_name == caller.backend_name


def test_kernel_input_hands_a_chunk_over_without_a_copy(tmp_path, mech):
    """A chunk's read-only arrays reach the compiled kernel as writable views of the same
    memory (no per-chunk copy in the kernel's input check); memory that is itself
    read-only is passed as it is (the kernel copies it), and the Trajectory stays
    read-only."""
    from grmtool.analysis.pipeline import kernel_input
    from grmtool.dynamics.kernels import as_input
    tr = _cycle()
    path = tmp_path / "c.csv"
    write_trajectory_csv(tr, path, mech.primary_joint_names)
    chunk = next(iter(file_chunks(mech, path)))
    assert not chunk.theta.flags.writeable
    v = kernel_input(chunk.theta)
    assert v.flags.writeable and np.shares_memory(v, chunk.theta)
    assert as_input(v) is v                          # no copy for the kernel
    assert not chunk.theta.flags.writeable
    frozen = np.zeros((4, 3))
    frozen.flags.writeable = False
    assert kernel_input(frozen) is frozen
    assert kernel_input(None) is None


class _ThinSink:
    holds_chunks = 0                 # reads each chunk only in add: the ring is reused

    def __init__(self, points):
        from grmtool.output.thinned import Thinned
        self.thin = Thinned(points)

    def add(self, r):
        self.thin.add(r)


@pytest.mark.parametrize("engine", ["numpy", pytest.param("generated", marks=pytest.mark.slow)])
def test_thinned_copy_is_every_kth_sample_of_the_run(mech, engine):
    """The plots' thinned copy (strided copies of each chunk, halved as it grows) holds
    exactly every stride-th sample of the whole run, bit for bit, also when the chunks
    live in reused output buffers (a copy, never a view of them)."""
    if engine == "generated":
        pytest.importorskip("numba")
    from grmtool.analysis.results import take
    tr = _cycle(rate_hz=4_000, repeat=3)            # 22 801 samples, 6 chunks
    sink = _ThinSink(points=600)
    drive(mech, array_chunks(tr, 4_100), [sink], engine=engine)
    got = sink.thin.result()
    assert sink.thin.stride > 2
    whole = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t, engine=engine)
    _same(got, take(whole, np.arange(0, tr.t.size, sink.thin.stride)))
    for name in ("motor_speed", "motor_power"):
        assert np.array_equal(getattr(got, name).array,
                              getattr(whole, name).array[::sink.thin.stride])


def test_prefetch_reads_ahead_in_order_and_raises_in_order():
    """prefetch yields every item in order while reading up to PREFETCH_DEPTH ahead (the
    reader is at most that far ahead of the caller), and an error of the iterator comes
    after the items before it."""
    import threading
    from grmtool.dynamics.parallel import PREFETCH_DEPTH, prefetch
    assert PREFETCH_DEPTH >= 2
    produced = []
    lock = threading.Lock()

    def source(n, fail_at=None):
        for k in range(n):
            if k == fail_at:
                raise ValueError(f"bad item {k}")
            with lock:
                produced.append(k)
            yield k
    got = []
    for item in prefetch(source(7)):
        with lock:
            ahead = len(produced) - len(got) - 1
        assert 0 <= ahead <= PREFETCH_DEPTH
        got.append(item)
    assert got == list(range(7))
    produced.clear()
    got = []
    with pytest.raises(ValueError, match="bad item 4"):
        for item in prefetch(source(7, fail_at=4)):
            got.append(item)
    assert got == [0, 1, 2, 3]


def test_kernel_threads_leave_a_core_to_the_reductions():
    """The kernel runs on every core but those the sinks keep busy in threads of their own
    (the AnalysisSink's reduction thread), at least one; every core (None) otherwise."""
    from grmtool.analysis.pipeline import kernel_threads
    from grmtool.dynamics.parallel import set_threads

    class Busy:
        background_threads = 1

    class Idle:
        pass
    try:
        for n in (1, 2, 4):
            set_threads(n)
            assert kernel_threads([Idle()]) is None
            assert kernel_threads([Busy()]) == max(1, n - 1)
            assert kernel_threads([Busy(), Idle()]) == max(1, n - 1)
    finally:
        set_threads(None)


def test_analysis_sink_says_when_its_reductions_take_a_thread(tmp_path):
    from grmtool.dynamics.parallel import set_threads
    from grmtool.output.sink import AnalysisSink, TableOptions
    try:
        set_threads(2)
        assert AnalysisSink(tmp_path / "a", tables=TableOptions(summary_only=True)).background_threads == 1
        assert AnalysisSink(tmp_path / "b").background_threads == 0     # every table written
        set_threads(1)
        assert AnalysisSink(tmp_path / "c", tables=TableOptions(summary_only=True)).background_threads == 0
    finally:
        set_threads(None)
