"""The reduced mass matrix and bias on random valid mechanisms (strategy
``strategies.mechanisms``: spur, internal and bevel pairs, actuators on primary or
secondary joints, differentials): M θ̈ + h = A ξ (two-step, numpy reference), M equals
Gᵀ crba G on the Pinocchio spanning tree, M is symmetric positive definite, and the
compiled and numpy engines agree."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, strategies as st

import grmtool
from grmtool.dynamics.mass_matrix import bias_forces, mass_matrix

from .conftest import budget
from .oracle import build_tree
from .strategies import mechanisms, motions
from .test_random_mechanisms import _record, load, margin, mismatch, workdir  # noqa: F401

REL = 1e-10


@budget(25)
@given(case=mechanisms(), data=st.data())
def test_equations_of_motion_on_random_mechanisms(case, data, workdir):
    _record("mass_matrix", case)
    mech = load(case, workdir)
    n = mech.n_primary
    theta, theta_d, theta_dd = data.draw(motions(n))
    xi = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, engine="numpy").motor_torque.array
    M = mass_matrix(mech, theta)
    h = bias_forces(mech, theta, theta_d)
    got = np.einsum("nij,nj->ni", M, theta_dd) + h
    r, w = mismatch(got, xi @ mech.A.T, REL)
    margin("M θ̈ + h = A ξ", r)
    assert r <= 1.0, f"M θ̈ + h differs from A ξ (column {w}: {r:.3g} x tol)"
    assert np.array_equal(M, M.transpose(0, 2, 1))
    # positive semi-definite: the strategy draws massless links too (M = 0 then)
    assert np.linalg.eigvalsh(M).min() >= -1e-12 * max(np.abs(M).max(), 1e-300)
    Mn = mass_matrix(mech, theta, engine="numpy")
    hn = bias_forces(mech, theta, theta_d, engine="numpy")
    np.testing.assert_allclose(Mn, M, rtol=0, atol=1e-13 * np.abs(M).max())
    np.testing.assert_allclose(hn, h, rtol=0, atol=1e-13 * max(np.abs(h).max(), 1e-9))
    # Pinocchio crba on the spanning tree, through G
    tree = build_tree(case.raw)
    idx = tree.index(mech.joint_names)
    q = theta @ mech.G.T
    for s in range(theta.shape[0]):
        H = np.array(pin.crba(tree.model, tree.data, tree.to_pin(mech.joint_names, q[s])))
        H = np.triu(H) + np.triu(H, 1).T
        Mp = mech.G.T @ H[np.ix_(idx, idx)] @ mech.G
        err = np.abs(M[s] - Mp).max() / max(np.abs(Mp).max(), 1e-300)
        margin("M = Gᵀ crba G", err / 1e-12)
        assert err <= 1e-12, f"M differs from Gᵀ crba G by {err:.3e} (relative)"
