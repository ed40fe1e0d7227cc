"""The topology kernel (``engine="compiled"``: the generated source with the model's
constants as an argument) equals the numpy reference implementation.

Both implement the same equations; the reference is the one written for reading. Every
output, every shipped mechanism (those outside tests/kernel_sets.py's default set in the
exhaustive run), with a time-varying load.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.dynamics.fast import HAVE_NUMBA
from kernel_sets import tier

ROOT = Path(__file__).resolve().parents[2]
MECHS = sorted(p for p in (ROOT / "mechanisms").glob("*.yaml") if not p.name.endswith("-sweep.yaml"))
FIELDS = ("motor_torque", "motor_speed", "motor_power", "tangential", "radial", "axial")

pytestmark = [pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed"),
              pytest.mark.slow]       # compiles kernels


def _arrays(r):
    out = {f: getattr(r, f).array for f in FIELDS}
    out.update(joint_force=r.joint_force, joint_moment=r.joint_moment,
               kinetic_energy=r.kinetic_energy, potential_energy=r.potential_energy,
               power_residual=r.power_residual)
    return out


@pytest.mark.parametrize("path", [pytest.param(p, id=p.stem, marks=tier(p.stem)) for p in MECHS])
def test_compiled_equals_numpy(path):
    mech = grmtool.load_mechanism(path)
    rng = np.random.default_rng(7)
    N = 293
    q, qd, qdd = rng.normal(size=(3, N, mech.n_primary))
    lf, lm = rng.normal(size=(2, N, 3))
    a = grmtool.inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm, engine="compiled")
    b = grmtool.inverse_dynamics(mech, q, qd, qdd, load_force=lf, load_moment=lm, engine="numpy")
    for key, x in _arrays(a).items():
        y = _arrays(b)[key]
        scale = max(float(np.abs(y).max()), 1.0)
        assert np.abs(x - y).max() <= 1e-12 * scale, key
    assert np.abs(a.axial_residual).max() < 1e-9 * max(1.0, np.abs(a.motor_torque.array).max())


def test_compiled_one_sample():
    mech = grmtool.load_mechanism(ROOT / "mechanisms" / "paper-3dof.yaml")
    z = np.zeros((1, 3))
    r = grmtool.inverse_dynamics(mech, z, z, z)
    assert r.motor_torque.array.shape == (1, 3)
    ref = grmtool.inverse_dynamics(mech, z, z, z, engine="numpy")
    assert np.allclose(r.motor_torque.array, ref.motor_torque.array, rtol=1e-12, atol=1e-12)
