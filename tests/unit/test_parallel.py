"""Threads over samples (grmtool.dynamics.parallel): the same numbers, bit for bit, for any count."""
from __future__ import annotations

import numpy as np
import pytest

from grmtool import load_mechanism
from grmtool.analysis import inverse_dynamics
from grmtool.analysis.engine import run_compiled_threads
from grmtool.dynamics.parallel import set_threads, split, threads
from grmtool.analysis.results import output_arrays

from pathlib import Path

MECH_DIR = Path(__file__).resolve().parents[2] / "mechanisms"


def _samples(n, N, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-3, 3, (N, n)), rng.uniform(-2, 2, (N, n)), rng.uniform(-5, 5, (N, n)))


def test_split_covers_the_range():
    parts = split(100_001, 3)
    assert parts[0].start == 0 and parts[-1].stop == 100_001
    assert all(a.stop == b.start for a, b in zip(parts[:-1], parts[1:]))
    assert max(p.stop - p.start for p in parts) - min(p.stop - p.start for p in parts) <= 1


@pytest.mark.slow
@pytest.mark.parametrize("loads", [False, True])
def test_identical_for_any_thread_count(loads):
    mech = load_mechanism(MECH_DIR / "paper-3dof.yaml")
    N = 90_001
    q, qd, qdd = _samples(mech.n_primary, N)
    rng = np.random.default_rng(3)
    lf = rng.normal(size=(N, 3)) if loads else None
    lm = rng.normal(size=(N, 3)) if loads else None
    ref = run_compiled_threads(mech, q, qd, qdd, lf, lm, engine="generated", n_threads=1)
    for n in (2, 3, 4):
        got = run_compiled_threads(mech, q, qd, qdd, lf, lm, engine="generated", n_threads=n)
        for key, a in ref.items():
            if key != "_O":
                assert np.array_equal(a, got[key]), (n, key)
    # and through the public API
    set_threads(1)
    try:
        a = output_arrays(inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm,
                                           engine="generated"))
        set_threads(2)
        b = output_arrays(inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm,
                                           engine="generated"))
    finally:
        set_threads(None)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.slow
def test_angles_beyond_the_trig_range_fall_back_alike():
    mech = load_mechanism(MECH_DIR / "paper-3dof.yaml")
    q, qd, qdd = _samples(mech.n_primary, 60_000, seed=1)
    q[45_000, 0] = 1e6                       # only the last part is beyond the range
    ref = run_compiled_threads(mech, q, qd, qdd, engine="generated", n_threads=1)
    got = run_compiled_threads(mech, q, qd, qdd, engine="generated", n_threads=3)
    for key, a in ref.items():
        assert np.array_equal(a, got[key]), key


def test_threads_setting(monkeypatch):
    set_threads(None)
    monkeypatch.setenv("GRMTOOL_THREADS", "3")
    assert threads() == 3
    set_threads(1)
    assert threads() == 1
    set_threads(None)
    monkeypatch.setenv("GRMTOOL_THREADS", "zero")
    from grmtool.errors import GrmError
    with pytest.raises(GrmError, match="GRMTOOL_THREADS"):
        threads()


@pytest.mark.slow
def test_streamed_with_reused_buffers_equals_one_call(tmp_path):
    """analyze_file reuses its output buffers from chunk to chunk (grmtool.dynamics.parallel
    .BufferRing) while the spectra thread still bins earlier chunks: the tables, summary
    and spectra equal those of one in-memory call, written at once."""
    import json
    from grmtool.analysis import analyze_file
    from grmtool.output.sink import write_analysis_files
    from grmtool.output.sink import AnalysisSink, TableOptions
    from grmtool.output.spectra import SpectraCollector
    from grmtool.trajectory.cycle import Dwell, Move, duty_cycle
    from grmtool.trajectory.motion import write_trajectory
    mech = load_mechanism(MECH_DIR / "paper-3dof.yaml")
    tr = duty_cycle([0, 0, 0], [Move([1.0, 0.5, -0.3], 0.9), Dwell(0.1)], return_to_start=True,
                    return_duration=0.9, repeat=16, rate_hz=10_000)
    assert tr.t.size > 6 * 45_000
    path = tmp_path / "c.parquet"
    write_trajectory(tr, path, mech.primary_joint_names)
    set_threads(2)
    try:
        s1 = analyze_file(mech, path, tmp_path / "stream", out_format="parquet", plots=False,
                          chunk_rows=45_000, spectra=True, engine="generated",
                          tables=TableOptions(tables=["gears", "checks"]))
    finally:
        set_threads(None)
    r = inverse_dynamics(mech, tr.theta, tr.theta_d, tr.theta_dd, t=tr.t, engine="generated")
    (tmp_path / "whole").mkdir()
    with AnalysisSink(tmp_path / "whole", fmt="parquet", plots=False, stage=False,
                      tables=TableOptions(tables=["gears", "checks"]),
                      spectra=SpectraCollector(mech)) as sink:
        sink.add(r)
        s2 = sink.finish()
    import pyarrow.parquet as pq
    for name in ("gears", "checks"):
        a = pq.read_table(tmp_path / "stream" / f"{name}.parquet")
        b = pq.read_table(tmp_path / "whole" / f"{name}.parquet")
        assert a.column_names == b.column_names
        for c in a.column_names:
            assert np.array_equal(a.column(c).to_numpy(), b.column(c).to_numpy()), (name, c)
    for group in ("actuators", "gears", "bearings"):
        for col, v in s2[group].items():
            assert s1[group][col]["peak"] == v["peak"] and s1[group][col]["at"] == v["at"]
            assert s1[group][col]["rms"] == pytest.approx(v["rms"], rel=1e-12)
    e1, e2 = s1["spectra"]["gears"], s2["spectra"]["gears"]
    for pair in e2:
        for k in ("equivalent_bending", "equivalent_contact"):
            assert (e1[pair][k] is None and e2[pair][k] is None) or \
                e1[pair][k] == pytest.approx(e2[pair][k], rel=1e-12)
    assert s1["spectra"]["rainflow"] == s2["spectra"]["rainflow"]


def test_cli_threads_last_only_for_the_command(tmp_path):
    """`analyze --threads N` sets the kernels' threads for that command; an in-process
    caller (a notebook, a test) keeps its own setting after it."""
    from typer.testing import CliRunner
    from grmtool.cli.app import app
    from grmtool.dynamics.parallel import _state
    set_threads(None)
    traj = MECH_DIR / "spur-1dof-swing.csv"
    r = CliRunner().invoke(app, ["analyze", str(MECH_DIR / "spur-1dof.yaml"), str(traj),
                                 "--out", str(tmp_path / "o"), "--no-plots", "--threads", "1"])
    assert r.exit_code == 0, r.stdout
    assert _state["threads"] is None
