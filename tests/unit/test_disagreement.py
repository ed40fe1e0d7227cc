"""`--verify`'s disagreement measure: round-off in a column that is zero by construction
(an out-of-plane moment of a planar mechanism) must not read as a disagreement, while a
real difference must."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

import grmtool
from grmtool.analysis.results import disagreement

MECH = Path(__file__).resolve().parents[2] / "mechanisms" / "planar-2dof-idler.yaml"


def _pair():
    mech = grmtool.load_mechanism(MECH)
    rng = np.random.default_rng(0)
    N, n = 50, mech.n_primary
    q = rng.uniform(-np.pi, np.pi, (N, n))
    qd, qdd = rng.normal(0, 2, (N, n)), rng.normal(0, 5, (N, n))
    a = grmtool.inverse_dynamics(mech, q, qd, qdd, engine="numpy")
    b = grmtool.inverse_dynamics(mech, q, qd, qdd, method="simultaneous")
    return a, b


def test_agreeing_methods_read_as_roundoff():
    a, b = _pair()
    assert np.abs(a.joint_moment - b.joint_moment).max() < 1e-12 * np.abs(b.joint_moment).max()
    d = disagreement(a, b)
    assert max(d.values()) < 1e-9, d


def test_a_real_difference_is_seen():
    a, b = _pair()
    moved = a.joint_moment.copy()
    moved[:, 0, 0] *= 1 + 1e-6
    d = disagreement(replace(a, joint_moment=moved), b)
    assert d["joint_moment"] > 1e-7
