"""Power balance and energies (spec section 10, check 2) and two-step == simultaneous
(check 1), on every shipped mechanism, as shipped and with an added end-effector load."""
from __future__ import annotations

import numpy as np
import pytest

import grmtool

from .pin_tree import (build_tree, column_mismatch, mechanism_files, random_motion,
                       with_random_load, write_yaml)

MECHS = mechanism_files()
MECH_IDS = [p.stem for p in MECHS]
LOAD_IDS = ["as-shipped", "with-load"]


def _variant(path, tmp_path, with_load: bool, seed: int):
    raw = build_tree(path).raw
    if not with_load:
        return grmtool.load_mechanism(path), raw
    raw = with_random_load(raw, np.random.default_rng(seed))
    return grmtool.load_mechanism(write_yaml(tmp_path / path.name, raw)), raw


def _extra_load(rng, N, with_load):
    if not with_load:
        return None, None
    return rng.normal(0.0, 10.0, (N, 3)), rng.normal(0.0, 1.0, (N, 3))


# ---- power balance ---------------------------------------------------------------------

@pytest.mark.parametrize("with_load", [False, True], ids=LOAD_IDS)
@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_power_residual(path, tmp_path, with_load):
    mech, _ = _variant(path, tmp_path, with_load, seed=41)
    rng = np.random.default_rng(43)
    N = 30
    theta, theta_d, theta_dd = random_motion(rng, N, mech.n_primary)
    ef, em = _extra_load(rng, N, with_load)
    for method in ("two-step", "simultaneous"):
        res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=ef,
                                       load_moment=em, method=method)
        p_max = np.abs(res.motor_power.array).max()
        assert p_max > 0
        worst = np.abs(res.power_residual).max()
        assert worst < 1e-9 * p_max, (
            f"{path.name} ({method}): power residual {worst:.3e} W, largest motor power"
            f" {p_max:.3e} W")


@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_energies_and_motor_power_against_pinocchio(path):
    """T and V from Pinocchio (V = -M g . c, zero at the base origin), motor speed =
    the actuated joint's relative rate, motor power = torque * speed."""
    mech = grmtool.load_mechanism(path)
    tree = build_tree(path)
    rng = np.random.default_rng(47)
    N = 10
    theta, theta_d, theta_dd = random_motion(rng, N, mech.n_primary)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    q, v = theta @ mech.G.T, theta_d @ mech.G.T
    T = np.array([tree.kinetic_energy(mech.joint_names, q[s], v[s]) for s in range(N)])
    V = np.array([tree.potential_energy(mech.joint_names, q[s]) for s in range(N)])
    np.testing.assert_allclose(res.kinetic_energy, T, rtol=0, atol=1e-9 * np.abs(T).max())
    # V's magnitude: the bodies' m |g| |c| (V itself can pass through zero)
    tree.forward(mech.joint_names, q[0])
    g = np.linalg.norm(tree.model.gravity.linear)
    e = sum(Y.mass * g * np.linalg.norm(tree.data.oMi[j].act(Y.lever))
            for j, Y in enumerate(tree.model.inertias) if j > 0)
    np.testing.assert_allclose(res.potential_energy, V, rtol=0, atol=1e-9 * max(e, np.abs(V).max()))
    speed = v[:, np.asarray(mech.actuator_joint)]
    np.testing.assert_allclose(res.motor_speed.array, speed, rtol=0, atol=1e-12 * np.abs(speed).max())
    np.testing.assert_allclose(res.motor_power.array, res.motor_torque.array * speed, rtol=1e-12,
                               atol=1e-12 * np.abs(res.motor_power.array).max())


@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_power_balance_by_energy_rate(path, tmp_path):
    """Independent of grmtool's own residual: along a smooth trajectory,
    Σ motor power + load power = d(T + V)/dt with T, V from Pinocchio and the time
    derivative by central differences (h = 1e-5 s: truncation ~h^2 ~ 1e-10, round-off
    ~eps E / h ~ 1e-11 of the energy scale; tolerance 1e-6 of the largest motor power)."""
    mech, raw = _variant(path, tmp_path, True, seed=53)
    tree = build_tree(raw)
    n = mech.n_primary
    rng = np.random.default_rng(59)
    c = rng.normal(0.0, 1.0, (4, n))                   # theta(t) = Σ c_k sin((k+1) t + k)
    k = np.arange(4)[:, None]

    def motion(t):
        t = np.atleast_1d(t)[:, None, None]
        arg = (k + 1) * t + k
        return ((c * np.sin(arg)).sum(1), (c * (k + 1) * np.cos(arg)).sum(1),
                (-c * (k + 1) ** 2 * np.sin(arg)).sum(1))

    ts = np.linspace(0.0, 3.0, 12)
    th, thd, thdd = motion(ts)
    res = grmtool.inverse_dynamics(mech, th, thd, thdd)
    f, m, p = tree.load_wrench()
    h = 1e-5
    names = mech.joint_names

    def energy(t):
        th1, thd1, _ = motion(t)
        q1, v1 = mech.G @ th1[0], mech.G @ thd1[0]
        return tree.kinetic_energy(names, q1, v1) + tree.potential_energy(names, q1)

    residual = np.zeros(len(ts))
    for s, t in enumerate(ts):
        dE = (energy(t + h) - energy(t - h)) / (2 * h)
        tree.forward(names, mech.G @ th[s], mech.G @ thd[s])
        M = tree.link_placement(tree.end_effector)
        pw = M.act(p)
        jid = tree.link_jid[tree.end_effector]
        omega = tree.data.oMi[jid].rotation @ tree.data.v[jid].angular
        p_load = (M.rotation @ f) @ tree.point_velocity(tree.end_effector, pw) + (M.rotation @ m) @ omega
        residual[s] = res.motor_power.array[s].sum() + p_load - dE
    p_max = np.abs(res.motor_power.array).max()
    assert np.abs(residual).max() < 1e-6 * p_max, (
        f"{path.name}: Σ P + P_load - d(T+V)/dt = {residual} (largest motor power {p_max:.3e})")


# ---- two-step == simultaneous ----------------------------------------------------------

def _outputs(r):
    return {"motor_torque": r.motor_torque.array, "tangential": r.tangential.array,
            "radial": r.radial.array, "axial": r.axial.array,
            "joint_force": r.joint_force, "joint_moment": r.joint_moment,
            **({"reducer_torque": r.reducer_torque.array} if r.reducer_torque is not None else {})}


def _zero_crossings(mech, raw, theta, theta_d, theta_dd, ef, em):
    """For every gear pair, samples on a straight line between two random samples whose
    tangential forces have opposite signs, at (and within 1e-12 .. 1e-6 of) the zero."""
    n = mech.n_primary
    X = np.concatenate([theta, theta_d, theta_dd] + ([ef, em] if ef is not None else []), axis=1)
    # a constant load or gravity can keep a tangential force on one side: add the same
    # samples with 30 times the accelerations, whose inertia forces dominate, and the
    # net end-effector load reversed (extra part = -2 constant - extra)
    fast = X.copy()
    fast[:, 2 * n:3 * n] *= 30.0
    if ef is not None:
        f0, m0, _ = build_tree(raw).load_wrench()
        fast[:, 3 * n:3 * n + 3] = -2 * f0 - ef
        fast[:, 3 * n + 3:] = -2 * m0 - em
    X = np.concatenate([X, fast])
    t = _eval(mech, X, n).tangential.array
    picked = []
    for u in range(t.shape[1]):
        pos, neg = np.flatnonzero(t[:, u] > 0), np.flatnonzero(t[:, u] < 0)
        assert len(pos) and len(neg), f"{mech.gears.names[u]}: no sign change among the samples"
        x0, x1 = X[pos[0]], X[neg[0]]
        lo, hi = 0.0, 1.0
        for _ in range(12):                         # 32-way bracketing, to ~1e-18
            lam = np.linspace(lo, hi, 33)
            Xs = x0 + lam[:, None] * (x1 - x0)
            tt = _eval(mech, Xs, n).tangential.array[:, u]
            i = int(np.flatnonzero(np.sign(tt[:-1]) != np.sign(tt[1:]))[0])
            lo, hi = lam[i], lam[i + 1]
            if hi - lo < 1e-17:
                break
        for d in (0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6):
            picked.append(x0 + (lo + d) * (x1 - x0))
    return np.array(picked)


def _eval(mech, Xs, n, method="two-step"):
    th, thd, thdd = Xs[:, :n], Xs[:, n:2 * n], Xs[:, 2 * n:3 * n]
    ef = Xs[:, 3 * n:3 * n + 3] if Xs.shape[1] > 3 * n else None
    em = Xs[:, 3 * n + 3:] if Xs.shape[1] > 3 * n else None
    return grmtool.inverse_dynamics(mech, th, thd, thdd, load_force=ef, load_moment=em,
                                    method=method)


@pytest.mark.parametrize("with_load", [False, True], ids=LOAD_IDS)
@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_two_step_equals_simultaneous(path, tmp_path, with_load):
    mech, raw = _variant(path, tmp_path, with_load, seed=61)
    rng = np.random.default_rng(67)
    n = mech.n_primary
    N = 40
    theta, theta_d, theta_dd = random_motion(rng, N, n)
    ef, em = _extra_load(rng, N, with_load)
    X = np.concatenate([theta, theta_d, theta_dd] + ([ef, em] if with_load else []), axis=1)
    if mech.gears.count:
        near_zero = _zero_crossings(mech, raw, theta, theta_d, theta_dd, ef, em)
        X = np.concatenate([X, near_zero])
        # the samples do bracket the zeros: some |t| tiny compared with its peak
        t = _eval(mech, X, n).tangential.array
        assert (np.abs(t).min(axis=0) < 1e-9 * np.abs(t).max(axis=0)).all()
    a = _eval(mech, X, n, "two-step")
    b = _eval(mech, X, n, "simultaneous")
    if b.inconsistent is not None:
        assert not np.any(b.inconsistent), "simultaneous: samples without a consistent solution"
    for key, got in _outputs(a).items():
        want = _outputs(b)[key]
        assert got.shape == want.shape
        rel, w, err, peak = column_mismatch(got, want)
        assert rel <= 1e-9, (f"{path.name}: {key} column {w}: two-step vs simultaneous differ by"
                             f" {err:.3e} (column peak {peak:.3e}), rel {rel:.3e}")
