"""Potential energy with a base link that has mass and its centre of mass off the origin.

checks.csv's potential_energy is the energy of the moving links (spec section 9): the
fixed base's m g c is a constant the power balance never sees. Every engine (numpy, the
generic compiled kernel, the generated kernel) must give the same V, and V must equal
the closed form of spur-1dof: V = m_arm g l_c sin(q) - m_pinion g 0.108 (the arm's com
at l_c = 0.2 from the shoulder; the pinion's com on its axis 0.108 below the shoulder).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import grmtool
from grmtool.dynamics.fast import HAVE_NUMBA

ROOT = Path(__file__).resolve().parents[2]
G = 9.81


@pytest.fixture(scope="module")
def heavy_base(tmp_path_factory):
    raw = yaml.safe_load((ROOT / "mechanisms" / "spur-1dof.yaml").read_text())
    raw["links"]["base"] = {"mass": 3.0, "com": [0.1, 0.2, -0.05],
                            "inertia": {"xx": 1e-2, "yy": 2e-2, "zz": 3e-2}}
    path = tmp_path_factory.mktemp("heavy-base") / "spur-1dof-heavy-base.yaml"
    path.write_text(yaml.safe_dump(raw))
    mech = grmtool.load_mechanism(path)
    assert mech.mass[0] == 3.0            # the base really has mass here
    return mech


def _motion(mech, N=300):
    rng = np.random.default_rng(11)
    return rng.normal(size=(3, N, mech.n_primary))


def _closed_form(q):
    return 2.0 * G * 0.2 * np.sin(q[:, 0]) - 0.6 * G * 0.108


def test_numpy_potential_energy_leaves_out_the_base(heavy_base):
    q, qd, qdd = _motion(heavy_base)
    r = grmtool.inverse_dynamics(heavy_base, q, qd, qdd, engine="numpy")
    np.testing.assert_allclose(r.potential_energy, _closed_form(q), rtol=0, atol=1e-12)


@pytest.mark.slow                        # compiles kernels
@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("engine", ["compiled", "generated"])
def test_compiled_engines_agree_with_numpy(heavy_base, engine):
    q, qd, qdd = _motion(heavy_base)
    a = grmtool.inverse_dynamics(heavy_base, q, qd, qdd, engine=engine)
    b = grmtool.inverse_dynamics(heavy_base, q, qd, qdd, engine="numpy")
    np.testing.assert_allclose(a.potential_energy, _closed_form(q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.potential_energy, b.potential_energy, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.kinetic_energy, b.kinetic_energy, rtol=1e-12, atol=1e-12)
    scale = max(1.0, float(np.abs(b.power_residual).max()))
    assert np.abs(a.power_residual - b.power_residual).max() <= 1e-12 * scale
