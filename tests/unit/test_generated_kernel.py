"""The kernel generated for one mechanism (:mod:`grmtool.dynamics.generated`) equals the
numpy reference implementation, and the topology kernel (the same source with the
constants as an argument, :mod:`grmtool.dynamics.fast`) to round-off.

Every output, every shipped mechanism, with and without time-varying loads; its sine and
cosine against numpy's; angles beyond its range of sine and cosine (the same kernel with
the C library's sine and cosine takes them); its stopped (profiling) variants; the
engine that "auto" picks; the on-disk cache. Random mechanisms run through it in
tests/property.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.analysis import GENERATED_MIN_SAMPLES, compiled_kernel, run_compiled
from grmtool.dynamics import generated
from grmtool.dynamics.fast import HAVE_NUMBA, two_step_fast
from kernel_sets import tier

ROOT = Path(__file__).resolve().parents[2]
MECHS = sorted(p for p in (ROOT / "mechanisms").glob("*.yaml") if not p.name.endswith("-sweep.yaml"))
KEYS = ("motor_torque", "motor_speed", "tangential", "radial", "axial", "joint_force",
        "joint_moment", "kinetic_energy", "potential_energy", "power_residual")

pytestmark = [pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed"),
              pytest.mark.slow]       # compiles kernels


def _motion(mech, N, seed=7, loads=True):
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.normal(size=(3, N, mech.n_primary))
    lf, lm = rng.normal(size=(2, N, 3)) if loads else (None, None)
    return q, qd, qdd, lf, lm


def _reference(mech, q, qd, qdd, lf, lm):
    r = grmtool.inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm, engine="numpy")
    out = {k: getattr(r, k).array for k in ("motor_torque", "motor_speed", "tangential",
                                            "radial", "axial")}
    out.update({k: getattr(r, k) for k in KEYS[5:]})
    return out


def _close(a: dict, b: dict, rel: float) -> None:
    for key in KEYS:
        x, y = np.asarray(a[key]), np.asarray(b[key])
        assert x.shape == y.shape, key
        scale = max(float(np.abs(y).max()), 1.0)
        assert np.abs(x - y).max() <= rel * scale, key


def _cases():
    # with end-effector loads on the default set (tests/kernel_sets.py); without them
    # (another kernel source) on a spur pair, an idler chain and a bevel wrist; the rest
    # in the exhaustive run
    for path in MECHS:
        yield pytest.param(path, True, id=f"{path.stem}-loads", marks=tier(path.stem))
        yield pytest.param(path, False, id=f"{path.stem}-no-loads", marks=tier(
            path.stem, ("spur-1dof", "planar-2dof-idler", "bendix-wrist")))


@pytest.mark.parametrize("path, loads", list(_cases()))
def test_generated_equals_numpy_and_topology(path, loads):
    mech = grmtool.load_mechanism(path)
    q, qd, qdd, lf, lm = _motion(mech, 301, loads=loads)
    gen = generated.two_step_generated(mech, q, qd, qdd, lf, lm)
    assert gen is not None
    _close(gen, _reference(mech, q, qd, qdd, lf, lm), 1e-12)
    # the topology kernel does the same operations (the same folds of 0 and ±1; the
    # products of two constants at run time): the same numbers
    topo = two_step_fast(mech, q, qd, qdd, lf, lm)
    for key in KEYS + ("axial_residual",):
        assert np.array_equal(gen[key], topo[key]), key
    assert np.abs(gen["axial_residual"]).max() < 1e-9 * max(1.0, np.abs(gen["motor_torque"]).max())


def test_sine_and_cosine_against_numpy():
    kernel = generated._load(generated.sincos_source())
    rng = np.random.default_rng(3)
    k = np.arange(-2000, 2001)
    x = np.concatenate([
        rng.uniform(-generated.TRIG_LIMIT, generated.TRIG_LIMIT, 200_000),
        rng.normal(size=10_000), k * (np.pi / 2), k * (np.pi / 4),
        np.nextafter(k * (np.pi / 2), np.inf), [0.0, -0.0, 5e-324, -1e-300, 1e-8]])
    c, s = np.empty_like(x), np.empty_like(x)
    assert kernel(x, c, s) == 0
    assert np.abs(c - np.cos(x)).max() <= 2.3e-16
    assert np.abs(s - np.sin(x)).max() <= 2.3e-16
    # beyond the range, the samples are counted
    far = np.array([generated.TRIG_LIMIT, -3e7, 1.0])
    assert kernel(far, np.empty(3), np.empty(3)) == 2


def test_angles_beyond_the_trig_range_go_to_the_c_library_variant():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    q, qd, qdd, lf, lm = _motion(mech, 50, loads=False)
    q[17, 1] = 3.0e5                      # a joint that has turned ~48,000 revolutions
    assert generated.two_step_generated(mech, q, qd, qdd) is None
    out = run_compiled(mech, q, qd, qdd, engine="generated")
    _close(out, _reference(mech, q, qd, qdd, None, None), 1e-12)


def test_stopped_variants_compute_what_they_profile():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "spur-1dof.yaml")
    q, qd, qdd, lf, lm = _motion(mech, 40)
    full = generated.two_step_generated(mech, q, qd, qdd, lf, lm)
    one = generated.two_step_generated(mech, q, qd, qdd, lf, lm, stop=1)
    two = generated.two_step_generated(mech, q, qd, qdd, lf, lm, stop=2)
    np.testing.assert_array_equal(one["kinetic_energy"], full["kinetic_energy"])
    np.testing.assert_array_equal(two["motor_torque"], full["motor_torque"])
    np.testing.assert_array_equal(two["tangential"], full["tangential"])


def test_preallocated_outputs_are_overwritten():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "planar-2dof-idler.yaml")
    q, qd, qdd, lf, lm = _motion(mech, 64, loads=False)
    first = generated.two_step_generated(mech, q, qd, qdd)
    kept = {k: np.array(v) for k, v in first.items() if k != "_O"}
    q2, qd2, qdd2, *_ = _motion(mech, 64, seed=8, loads=False)
    again = generated.two_step_generated(mech, q2, qd2, qdd2, out=first)
    assert again is first
    _close(again, _reference(mech, q2, qd2, qdd2, None, None), 1e-12)
    assert not np.array_equal(kept["motor_torque"], again["motor_torque"])


def test_auto_takes_the_generated_kernel_for_long_runs_or_once_compiled(tmp_path, monkeypatch):
    from grmtool.analysis import pick_engine
    from grmtool.dynamics import kernelcache
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "ring-1dof.yaml")
    assert compiled_kernel(mech, 10, engine="compiled") == "topology"
    assert compiled_kernel(mech, 10, engine="generated") == "generated"
    assert pick_engine(mech, GENERATED_MIN_SAMPLES) == "generated"
    session_cache = kernelcache.configured_dir()
    # a new cache folder holds no kernel of this mechanism: the reference runs ...
    monkeypatch.setenv("GRMTOOL_CACHE_DIR", str(tmp_path / "kernels"))
    kernelcache._LOADED.clear()
    assert pick_engine(mech, 10) == "numpy"
    # ... until one has been compiled (here, in the session's cache): then it is taken
    # for any length, but only for its own variant (loads or not)
    monkeypatch.setenv("GRMTOOL_CACHE_DIR", str(session_cache))
    q, qd, qdd, *_ = _motion(mech, 10, loads=False)
    generated.two_step_generated(mech, q, qd, qdd)
    kernelcache._LOADED.clear()
    assert pick_engine(mech, 10) == "generated"
    assert pick_engine(mech, 10, has_load_force=True) == "numpy"


def test_an_unwritable_cache_falls_back_to_a_temporary_folder(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    from grmtool.dynamics import kernelcache
    # (the private temporary folder of this process: here the session's, whose kernels
    # the tests above compiled, so that this test compiles none)
    monkeypatch.setattr(kernelcache, "_FALLBACK", kernelcache.configured_dir())
    monkeypatch.setenv("GRMTOOL_CACHE_DIR", str(blocker / "kernels"))
    kernelcache._LOADED.clear()
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "spur-1dof.yaml")
    q, qd, qdd, *_ = _motion(mech, 5, loads=False)
    out = generated.two_step_generated(mech, q, qd, qdd)
    _close(out, _reference(mech, q, qd, qdd, None, None), 1e-12)
