"""Friction in both compiled kernels (dynamics/emit_friction.py: the fixed point per
sample inside the kernel) against the numpy reference (dynamics/two_step.py
two_step_with_friction, the fixed point over all samples): every output, the friction
terms included, on every shipped mechanism with typical and with heavy friction, on
the shipped lossy Bendix wrist and on the reducer arm with friction; the same numbers
for any thread count; the self-locking case warns as on numpy."""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.analysis import inverse_dynamics
from grmtool.analysis.engine import run_compiled_threads
from grmtool.dynamics.fast import HAVE_NUMBA
from grmtool.dynamics.parallel import MIN_PART

from kernel_sets import DEFAULT, tier

from .test_friction import SHIPPED, motion, shipped

ROOT = Path(__file__).resolve().parents[2]
FRICTION = ROOT / "mechanisms" / "friction" / "bendix-wrist-friction.yaml"
REL = 1e-12            # of each output's peak over the samples

pytestmark = [pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed"),
              pytest.mark.slow]       # compiles kernels

FRICTION_FIELDS = ("mesh_couple", "mesh_loss", "mesh_input", "bearing_torque",
                   "bearing_loss", "rotor_torque", "rotor_loss")


def _outputs(r) -> dict:
    out = {k: getattr(r, k).array for k in ("motor_torque", "tangential", "radial", "axial")}
    out.update(joint_force=r.joint_force, joint_moment=r.joint_moment,
               kinetic_energy=r.kinetic_energy, power_loss=r.friction.power_loss)
    out.update({k: getattr(r.friction, k) for k in FRICTION_FIELDS})
    if r.reducer_torque is not None:
        out["reducer_torque"] = r.reducer_torque.array
    return out


def _worst(got: dict, want: dict) -> float:
    worst = 0.0
    for key, y in want.items():
        if y.size:
            err = np.abs(got[key] - y).max() / max(np.abs(y).max(), 1e-300)
            worst = max(worst, float(err))
            assert err <= REL, (key, err)
    return worst


def _cases():
    # one case per kernel: the topology kernel ("compiled") on every shipped mechanism
    # with both coefficient sets (one compile per mechanism and set), the generated
    # kernel on the typical set (it does the same operations from the same generator;
    # test_shipped_lossy_file runs it on the lossy wrist file too). The default run: the
    # typical set on tests/kernel_sets.py's mechanisms but the reducer arm (its friction
    # kernels take 25-30 s to compile), the generated kernel on a spur pair, an idler
    # chain and a bevel wrist, the lossy set on a spur pair and the paper's arm; the
    # rest in the exhaustive run
    sets = (("typical", {}), ("lossy", {"efficiency": 0.9, "bearing_mu": 0.004}))
    for path in SHIPPED:
        for name, coeffs in sets:
            for engine in (("generated", "compiled") if name == "typical" else ("compiled",)):
                default = {("typical", "compiled"): tuple(d for d in DEFAULT
                                                          if d != "reducer-arm-sized"),
                           ("typical", "generated"): ("spur-1dof", "planar-2dof-idler",
                                                      "bendix-wrist"),
                           ("lossy", "compiled"): ("spur-1dof", "paper-3dof")}[name, engine]
                yield pytest.param(path, coeffs, engine, id=f"{path.stem}-{name}-{engine}",
                                   marks=tier(path.stem, default))


@pytest.mark.parametrize("path, coeffs, engine", list(_cases()))
def test_compiled_equals_numpy_with_friction(path, coeffs, engine):
    mech = shipped(path, **coeffs)
    assert mech.has_friction
    th = motion(mech, N=157, seed=5)
    rng = np.random.default_rng(3)
    lf, lm = rng.normal(size=(2, 157, 3))
    ref = inverse_dynamics(mech, *th, load_force=lf, load_moment=lm, engine="numpy")
    r = inverse_dynamics(mech, *th, load_force=lf, load_moment=lm, engine=engine)
    _worst(_outputs(r), _outputs(ref))
    scale = np.abs(ref.motor_power.array).max()
    assert np.abs(r.power_residual - ref.power_residual).max() <= 1e-12 * scale
    assert np.abs(r.axial_residual).max() <= 1e-9 * np.abs(ref.motor_torque.array).max()
    assert r.friction.change <= 1e-12 and r.friction.iterations <= 40


@pytest.mark.exhaustive            # (two more friction kernels; bendix-wrist-typical above)
def test_shipped_lossy_file():
    mech = grmtool.load_mechanism(FRICTION)
    th = motion(mech, N=211, seed=9)
    ref = inverse_dynamics(mech, *th, engine="numpy")
    for engine in ("generated", "compiled"):
        _worst(_outputs(inverse_dynamics(mech, *th, engine=engine)), _outputs(ref))


def test_same_numbers_for_any_thread_count():
    mech = grmtool.load_mechanism(FRICTION)
    N = 2 * MIN_PART + 17
    th = motion(mech, N=N, seed=2)
    one = run_compiled_threads(mech, *th, engine="generated", n_threads=1)
    one = {k: np.array(v) for k, v in one.items() if k != "_O"}
    for n in (2, 3):
        many = run_compiled_threads(mech, *th, engine="generated", n_threads=n)
        for key, v in one.items():
            assert np.array_equal(many[key], v), (n, key)


def test_self_locking_warns_on_compiled_engines():
    """The fixed point of test_friction_cli's self-locking shoulder does not converge; both
    compiled kernels warn, as the reference does."""
    import yaml
    from grmtool.model.compile import compile_mechanism
    from grmtool.schema import parse_spec
    data = yaml.safe_load((ROOT / "mechanisms" / "spur-1dof.yaml").read_text())
    data["joints"]["shoulder"]["bearing"] = {"friction": {"mu": 0.9, "diameter": 0.3}}
    mech = compile_mechanism(parse_spec(data, None, "locked.yaml"))
    q = np.full((5, 1), 0.3)
    for engine in ("numpy", "generated", "compiled"):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            inverse_dynamics(mech, q, np.ones_like(q), np.zeros_like(q), engine=engine)
        assert any("did not converge" in str(w.message) for w in caught), engine
