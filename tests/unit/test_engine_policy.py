"""The engine policy and the checks where arguments enter: one list of engines; unknown
engines and invalid method/engine pairs raise a ValueError listing the valid ones; the
kernel wrappers check shapes; "auto" runs short trajectories on the numpy reference
without importing numba; no cache keeps a Mechanism alive; --engine on the commands."""
from __future__ import annotations

import gc
import os
import subprocess
import sys
import weakref
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.analysis import (ENGINES, GENERATED_MIN_SAMPLES, METHOD_ENGINES, check_engine,
                              pick_engine)

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "mechanisms" / "paper-3dof.yaml"
REACH = ROOT / "mechanisms" / "paper-3dof-reach.csv"


def _motion(mech, N, seed=0):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1, 1, (N, mech.n_primary)) for _ in range(3)]


def test_one_list_of_engines():
    from grmtool.cli.app import EngineChoice
    from grmtool.cli.sweep_cmd import Engine as SweepEngine
    from grmtool.dynamics import ENGINES as DYN
    assert ENGINES == DYN == ("auto", "generated", "compiled", "numpy")
    assert tuple(e.value for e in EngineChoice) == ENGINES
    assert tuple(e.value for e in SweepEngine) == ENGINES
    assert METHOD_ENGINES["two-step"] == ENGINES


def test_an_unknown_engine_is_refused_with_the_valid_ones():
    mech = grmtool.load_mechanism(PAPER)
    q, qd, qdd = _motion(mech, 5)
    with pytest.raises(ValueError, match="unknown engine 'fastest'; use one of: auto,"
                                         " generated, compiled, numpy"):
        grmtool.inverse_dynamics(mech, q, qd, qdd, engine="fastest")
    with pytest.raises(ValueError, match="unknown method 'three-step'; use one of: two-step,"
                                         " simultaneous"):
        grmtool.inverse_dynamics(mech, q, qd, qdd, method="three-step")


@pytest.mark.parametrize("engine", ["generated", "compiled"])
def test_the_simultaneous_method_refuses_a_compiled_engine(engine):
    mech = grmtool.load_mechanism(PAPER)
    q, qd, qdd = _motion(mech, 5)
    with pytest.raises(ValueError, match=f"engine '{engine}' does not run method"
                                         " 'simultaneous'; its engines: auto, numpy"):
        grmtool.inverse_dynamics(mech, q, qd, qdd, method="simultaneous", engine=engine)
    for ok in METHOD_ENGINES["simultaneous"]:
        check_engine("simultaneous", ok)


@pytest.mark.parametrize("wrapper", ["two_step_fast", "two_step_generated"])
def test_the_kernel_wrappers_check_shapes(wrapper):
    from grmtool.dynamics import fast, generated
    fn = getattr(fast, wrapper, None) or getattr(generated, wrapper)
    mech = grmtool.load_mechanism(PAPER)
    q = np.zeros((1000, 3))
    with pytest.raises(ValueError, match=r"theta_d has shape \(10, 3\), expected \(1000, 3\)"
                                         r" \(as theta \(1000, 3\)\)"):
        fn(mech, q, np.zeros((10, 3)), q)
    with pytest.raises(ValueError, match=r"theta_dd has shape \(1000, 2\), expected \(1000, 3\)"):
        fn(mech, q, q, np.zeros((1000, 2)))
    with pytest.raises(ValueError, match=r"theta has shape \(1000, 4\), expected \(N, 3\)"):
        fn(mech, np.zeros((1000, 4)), q, q)
    with pytest.raises(ValueError, match=r"load_force has shape \(999, 3\), expected \(1000, 3\)"):
        fn(mech, q, q, q, load_force=np.zeros((999, 3)))


def test_auto_takes_the_reference_for_short_runs_and_compiles_only_when_it_pays(monkeypatch):
    from grmtool.dynamics import generated
    mech = grmtool.load_mechanism(PAPER)
    monkeypatch.setattr(generated, "available", lambda *a, **k: False)
    assert pick_engine(mech, 2001) == "numpy"
    assert pick_engine(mech, GENERATED_MIN_SAMPLES - 1) == "numpy"
    assert pick_engine(mech, GENERATED_MIN_SAMPLES) == "generated"
    assert pick_engine(mech, 10**6, method="simultaneous") == "numpy"
    for e in ("generated", "compiled", "numpy"):
        assert pick_engine(mech, 10, engine=e) == e
    monkeypatch.setattr(generated, "available", lambda *a, **k: True)
    assert pick_engine(mech, 10) == "generated"          # compiled before: free to use


NO_NUMBA = r'''
import sys
import grmtool
from grmtool.trajectory import read_trajectory_csv
mech = grmtool.load_mechanism(sys.argv[1])
traj = read_trajectory_csv(sys.argv[2], mech.primary_joint_names)
for engine in ("auto", "numpy"):
    r = grmtool.analyze(mech, traj, engine=engine)
    r2 = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, engine=engine,
                                  method="simultaneous")
from grmtool.analysis import analyze_file
from grmtool.sizing.run import run_report
out = sys.argv[3]
analyze_file(mech, sys.argv[2], out + "/analysis", plots=False, spectra=True)
run_report(sys.argv[4], sys.argv[2], out=out + "/report", plots=False)
print(r.samples, "numba" in sys.modules)
'''


@pytest.mark.slow
def test_a_short_run_imports_no_numba(tmp_path):
    """With an empty kernel cache, "auto" analyses the shipped 2001 samples on the
    reference, and numba is never imported: not by the API, nor by an analysis folder
    with its spectra, nor by a report (its inertia ratios need the mass matrix)."""
    env = dict(os.environ, GRMTOOL_CACHE_DIR=str(tmp_path / "empty"), PYTHONPATH=str(ROOT))
    sized = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
    r = subprocess.run([sys.executable, "-c", NO_NUMBA, str(PAPER), str(REACH), str(tmp_path),
                        str(sized)], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["2001", "False"]
    assert "compiling" not in r.stderr


def test_no_cache_keeps_a_mechanism_alive():
    from grmtool.dynamics import fast, generated
    mech = grmtool.load_mechanism(PAPER)
    fast.get_fast_model(mech)
    generated._source(mech, False, False, 3)
    before = (len(fast._CACHE), len(generated._SOURCES))
    ref = weakref.ref(mech)
    del mech
    gc.collect()
    assert ref() is None
    assert (len(fast._CACHE), len(generated._SOURCES)) == (before[0] - 1, before[1] - 1)


def test_caches_stay_bounded_over_many_mechanisms():
    from grmtool.dynamics import fast, generated
    start = (len(fast._CACHE), len(generated._SOURCES))
    for _ in range(10):
        mech = grmtool.load_mechanism(PAPER)
        fast.get_fast_model(mech)
        generated._source(mech, False, False, 3)
    del mech
    gc.collect()
    assert (len(fast._CACHE), len(generated._SOURCES)) == start


def test_analyze_and_report_take_engine(tmp_path):
    from typer.testing import CliRunner
    from grmtool.cli.app import app
    traj = tmp_path / "short.csv"
    traj.write_text("".join(REACH.read_text().splitlines(keepends=True)[:101]))
    r = CliRunner().invoke(app, ["analyze", str(PAPER), str(traj), "--out", str(tmp_path / "a"),
                                 "--no-plots", "--engine", "numpy"])
    assert r.exit_code == 0, r.output
    sized = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
    r = CliRunner().invoke(app, ["report", str(sized), str(traj), "--out", str(tmp_path / "r"),
                                 "--no-plots", "--engine", "numpy"])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["analyze", str(PAPER), str(traj), "--out", str(tmp_path / "b"),
                                 "--engine", "fastest"])
    assert r.exit_code == 2
