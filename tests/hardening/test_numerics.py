"""Numerical edge cases: a mesh force passing through zero (the |t| terms change sign),
samples without a sign-consistent solution, and near-singular geometry.

The zero crossings are checked against closed forms worked out by hand from the two
shipped one-gear mechanisms (see their file headers), not against grmtool itself.
"""
from __future__ import annotations

import json
import re

import numpy as np
import pytest
from scipy.optimize import brentq

import grmtool
import grmtool.trajectory
import grmtool.dynamics.simultaneous as simultaneous_module
from hardening_helpers import IDLER, MECH_DIR, PAPER, SPUR, run

PHI = np.deg2rad(20.0)
G = 9.81
ENGINES = [pytest.param("two-step", "compiled", marks=pytest.mark.slow),   # (compiles)
           ("two-step", "numpy"), ("simultaneous", "auto")]
ENGINE_IDS = ["two-step-compiled", "two-step-numpy", "simultaneous"]


def _with_crossings(t: np.ndarray, f, q, qd, qdd):
    """``t`` plus the exact times where ``f`` (a function of t) crosses zero, sorted, and
    the analytic q, qd, qdd there; returns (t, q, qd, qdd, crossing times)."""
    ft = f(t)
    roots = [brentq(f, a, b, xtol=1e-15) for a, b, fa, fb in
             zip(t[:-1], t[1:], ft[:-1], ft[1:]) if fa * fb < 0]
    assert roots, "the trajectory has no zero crossing"
    tt = np.sort(np.concatenate([t, roots]))
    return tt, q(tt), qd(tt), qdd(tt), np.array(roots)


# ---------------------------------------------------------------- spur-1dof, closed form
# arm: m = 2 kg, com 0.2 m from the shoulder axis, zz = 0.028; I_O = 0.028 + 2 * 0.2^2.
# pinion: 0.6 kg, J = 6e-5, com 0.05 m below its frame along its axis; r_arm = 0.09,
# r_pinion = 0.018, q_motor = -5 q; gravity -9.81 along y0; gear plane at z0 = -0.04.
M_ARM, L_ARM, I_O = 2.0, 0.2, 0.028 + 2.0 * 0.2 ** 2
M_PIN, J_PIN, C_PIN = 0.6, 6.0e-5, -0.05
R_ARM, R_PIN, Z_MESH = 0.090, 0.018, -0.04


def spur_closed_form(q, qd, qdd):
    """Every output of spur-1dof by hand (arrays over samples)."""
    tau = I_O * qdd + M_ARM * G * L_ARM * np.cos(q)       # torque the mesh puts on the arm
    t = tau / R_ARM                                        # moment of (t, -radial, 0) at P
    radial = -np.tan(PHI) * np.abs(t)                      # separating, whatever sign t has
    xi = -5.0 * J_PIN * qdd - R_PIN * t                    # pinion's axial balance
    # mesh frame of the pinion: x = +y0 (pinion centre -> pitch point), z = z0, y = -x0;
    # the arm's force on the pinion is radial x + t y: (-t, radial, 0) in frame 0
    f_on_arm = np.stack([t, -radial, 0 * t], axis=1)
    p_mesh = np.array([0.0, -R_ARM, Z_MESH])
    er = np.stack([np.cos(q), np.sin(q), 0 * q], axis=1)
    et = np.stack([-np.sin(q), np.cos(q), 0 * q], axis=1)
    a_com = L_ARM * (-(qd ** 2)[:, None] * er + qdd[:, None] * et)
    gravity = np.array([0.0, -G, 0.0])
    reaction = M_ARM * a_com - f_on_arm - M_ARM * gravity  # base on arm, frame 0
    moment = -np.cross(p_mesh, f_on_arm)                   # x, y: nothing else has any
    shoulder = {"fx": np.einsum("ij,ij->i", reaction, er), "fy": np.einsum("ij,ij->i", reaction, et),
                "fz": reaction[:, 2], "mx": np.einsum("ij,ij->i", moment, er),
                "my": np.einsum("ij,ij->i", moment, et)}
    # pinion: fixed axis, com on it; base on pinion = -(arm on pinion) - weight
    r_pin = np.stack([t, -radial + M_PIN * G, 0 * t], axis=1)
    motor = {"radial": np.hypot(r_pin[:, 0], r_pin[:, 1]), "axial": np.abs(r_pin[:, 2]),
             "tilt": np.full_like(q, M_PIN * G * abs(C_PIN))}
    return {"tangential": t, "radial": radial, "axial": 0 * t, "torque": xi,
            "shoulder": shoulder, "motor": motor}


def spur_motion():
    """An oscillation whose mesh force changes sign several times (gravity against
    inertia), sampled at 1 kHz, plus the exact crossing times."""
    q = lambda t: 1.2 + 0.8 * np.sin(3.0 * t)
    qd = lambda t: 2.4 * np.cos(3.0 * t)
    qdd = lambda t: -7.2 * np.sin(3.0 * t)
    tau = lambda t: I_O * qdd(t) + M_ARM * G * L_ARM * np.cos(q(t))
    return _with_crossings(np.linspace(0.0, 2.0, 2001), tau, q, qd, qdd)


def _close(a, b, scale, what):
    err = np.abs(np.asarray(a) - np.asarray(b)).max()
    assert err <= 1e-10 * scale, f"{what}: off by {err:.3g} (scale {scale:.3g})"


@pytest.mark.parametrize("method, engine", ENGINES, ids=ENGINE_IDS)
def test_zero_crossing_spur_exact(method, engine):
    """Through every zero of the tangential force (the sign of |t| flips) the mesh
    components, the motor torque and both bearings' reactions equal the closed form, and
    at the crossings the radial component vanishes and the reactions are those of gravity
    and inertia alone."""
    mech = grmtool.load_mechanism(SPUR)
    t, q, qd, qdd, roots = spur_motion()
    res = grmtool.inverse_dynamics(mech, q[:, None], qd[:, None], qdd[:, None], t=t,
                                   method=method, engine=engine)
    ref = spur_closed_form(q, qd, qdd)
    tmax = np.abs(ref["tangential"]).max()
    assert np.sign(ref["tangential"]).min() < 0 < np.sign(ref["tangential"]).max()
    _close(res.tangential["g_pa"], ref["tangential"], tmax, "tangential")
    _close(res.radial["g_pa"], ref["radial"], tmax, "radial")
    _close(res.axial["g_pa"], ref["axial"], tmax, "axial")
    _close(res.motor_torque["M1"], ref["torque"], R_PIN * tmax, "motor torque")
    bearing = res.bearing
    fscale = tmax + M_ARM * G
    for key, value in ref["shoulder"].items():
        _close(bearing["shoulder"][key], value, fscale, f"shoulder.{key}")
    for key, value in ref["motor"].items():
        _close(bearing["motor"][key], value, fscale, f"motor.{key}")
    at = np.isin(t, roots)
    assert at.sum() == len(roots)
    assert np.abs(res.tangential["g_pa"][at]).max() < 1e-12 * tmax
    assert np.abs(res.radial["g_pa"][at]).max() < 1e-12 * tmax
    # at a crossing the shoulder carries gravity and inertia only, the pinion its weight
    np.testing.assert_allclose(bearing["motor"]["radial"][at], M_PIN * G, rtol=1e-12)
    if method == "simultaneous":
        assert not res.inconsistent.any()


# ---------------------------------------------------------------- ring-1dof, closed form
def test_zero_crossing_internal_pair_exact():
    """ring-1dof (internal pair, vertical axis): |t| = I_O |qdd| / r_ring, and the
    pinion bearing carries |t| / cos(phi) radially and its weight axially, with no tilt,
    through the zeros of qdd in both methods."""
    mech = grmtool.load_mechanism(MECH_DIR / "ring-1dof.yaml")
    i_o, r_ring, m_pin = 0.1162, 0.120, 0.7
    q = lambda t: 0.5 * np.sin(2.0 * t) + 0.1 * t
    qd = lambda t: np.cos(2.0 * t) + 0.1
    qdd = lambda t: -2.0 * np.sin(2.0 * t)
    t, qs, qds, qdds, roots = _with_crossings(np.linspace(0.05, 3.0, 500), qdd, q, qd, qdd)
    for method in ("two-step", "simultaneous"):
        res = grmtool.inverse_dynamics(mech, qs[:, None], qds[:, None], qdds[:, None], t=t,
                                       method=method)
        tabs = i_o * np.abs(qdds) / r_ring
        scale = tabs.max()
        _close(np.abs(res.tangential["g_pr"]), tabs, scale, f"{method} |t|")
        _close(res.radial["g_pr"], -np.tan(PHI) * tabs, scale, f"{method} radial")
        _close(res.axial["g_pr"], 0 * tabs, scale, f"{method} axial")
        _close(res.motor_torque["M1"], (i_o / 6 + 6 * 8.0e-5) * qdds, 0.02 * np.abs(qdds).max(),
               f"{method} motor torque")
        _close(res.bearing["motor"]["radial"], tabs / np.cos(PHI), scale, f"{method} bearing")
        _close(res.bearing["motor"]["axial"], m_pin * G + 0 * tabs, scale, f"{method} axial")
        _close(res.bearing["motor"]["tilt"], 0 * tabs, scale, f"{method} tilt")
        at = np.isin(t, roots)
        assert at.sum() == len(roots) and np.abs(res.tangential["g_pr"][at]).max() < 1e-12 * scale


def test_zero_crossing_bevel_pairs_both_methods_agree():
    """paper-3dof (bevel pairs with axial components): at samples where a tangential
    force crosses zero both methods give the same reactions, and each pair's radial and
    axial components are its constant coefficients times |t| on both sides."""
    mech = grmtool.load_mechanism(PAPER)
    N = 400
    t = np.linspace(0.0, 4.0, N)
    w = np.array([1.1, 1.7, 2.3])
    theta = 0.6 * np.sin(w * t[:, None])
    theta_d = 0.6 * w * np.cos(w * t[:, None])
    theta_dd = -0.6 * w ** 2 * np.sin(w * t[:, None])
    a = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, method="two-step")
    b = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, method="simultaneous")
    assert not b.inconsistent.any()
    gs = mech.gears
    tang = a.tangential.array
    flips = np.nonzero(np.any(np.diff(np.sign(tang), axis=0) != 0, axis=1))[0]
    assert len(flips) >= 4, "the motion should make some mesh force change sign"
    near = np.unique(np.concatenate([flips, flips + 1]))
    for r in (a, b):
        mag = np.abs(r.tangential.array)
        np.testing.assert_allclose(r.radial.array, gs.radial_coef * mag, rtol=0, atol=1e-9 * mag.max())
        np.testing.assert_allclose(r.axial.array, gs.axial_coef * mag, rtol=0, atol=1e-9 * mag.max())
    fs = np.abs(a.joint_force).max()
    np.testing.assert_allclose(b.joint_force[near], a.joint_force[near], rtol=0, atol=1e-9 * fs)
    np.testing.assert_allclose(b.joint_moment[near], a.joint_moment[near], rtol=0,
                               atol=1e-9 * np.abs(a.joint_moment).max())
    np.testing.assert_allclose(b.tangential.array[near], tang[near], rtol=0,
                               atol=1e-9 * np.abs(tang).max())


# ---------------------------------------------------------------- sign-inconsistent samples
def test_tangential_forces_do_not_depend_on_the_sign_guess():
    """Why a valid mechanism always has a sign-consistent solution: the tangential forces
    solved with every sign guessed +1 or every sign guessed -1 are the same (the radial
    and axial components have no moment about the axes that fix t), so one re-solve
    always settles the signs. A truly inconsistent sample cannot be built from a file the
    loader accepts; the flagging is exercised below by cutting the iterations short."""
    from grmtool.dynamics.kinematics import inertia_wrenches, joint_frames, link_motion
    from grmtool.dynamics.loads import mesh_placement
    for name in ("paper-3dof", "bendix-wrist", "planar-2dof-idler", "ring-1dof"):
        mech = grmtool.load_mechanism(MECH_DIR / f"{name}.yaml")
        rng = np.random.default_rng(3)
        th = rng.normal(size=(20, mech.n_primary))
        motion = link_motion(mech, th, th, th)
        f_star, n_star = inertia_wrenches(mech, motion)
        jrot, jcentre = joint_frames(mech, motion)
        mframes, mpoints = mesh_placement(mech, motion)
        full = grmtool.inverse_dynamics(mech, th, th, th, method="simultaneous")
        for guess in (1.0, -1.0):
            M = simultaneous_module._assemble(mech, motion.com, jrot, jcentre, mframes, mpoints,
                                              np.full((20, mech.gears.count), guess))
            sol_t = _solve_t(mech, motion, f_star, n_star, M)
            np.testing.assert_allclose(sol_t, full.tangential.array, rtol=1e-9,
                                       atol=1e-9 * np.abs(full.tangential.array).max())


def _solve_t(mech, motion, f_star, n_star, M):
    """Tangential forces of the simultaneous system with matrix M (the right-hand side as
    simultaneous() builds it)."""
    from grmtool.dynamics.simultaneous import balance_rhs
    J, na = mech.n_joints, mech.n_actuators
    rhs = balance_rhs(mech, motion, f_star, n_star)
    sol = np.linalg.solve(M, rhs[..., None])[..., 0]
    return sol[:, 5 * J + na:]


def test_unsettled_signs_are_flagged_not_hidden(tmp_path, monkeypatch):
    """With one sign iteration the signs cannot settle on samples where a tangential
    force is negative: exactly those samples are flagged in res.inconsistent, the others
    are exact, and `grmtool analyze --method simultaneous` records the count in
    summary.json (residuals.sign_inconsistent_samples)."""
    mech = grmtool.load_mechanism(SPUR)
    t, q, qd, qdd, _ = spur_motion()
    th, thd, thdd = q[:, None], qd[:, None], qdd[:, None]
    exact = grmtool.inverse_dynamics(mech, th, thd, thdd, method="simultaneous")
    assert not exact.inconsistent.any()
    tang = exact.tangential.array
    negative = np.any(tang < -1e-12 * np.abs(tang).max(axis=1, keepdims=True), axis=1)
    assert 0 < negative.sum() < len(t)
    monkeypatch.setattr(simultaneous_module, "MAX_SIGN_ITERATIONS", 1)
    cut = grmtool.inverse_dynamics(mech, th, thd, thdd, method="simultaneous")
    np.testing.assert_array_equal(cut.inconsistent, negative)
    ok = ~negative
    np.testing.assert_allclose(cut.motor_torque.array[ok], exact.motor_torque.array[ok],
                               rtol=1e-12, atol=1e-12)
    # through the CLI
    traj = tmp_path / "traj.csv"
    grmtool.trajectory.write_trajectory_csv(
        grmtool.trajectory.trajectory_from_arrays(t, th, thd, thdd), traj,
        mech.primary_joint_names)
    r = run("analyze", SPUR, traj, "--out", tmp_path / "out", "--method", "simultaneous",
            "--no-plots")
    assert r.exit_code == 0, r.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["residuals"]["sign_inconsistent_samples"] == int(negative.sum())


def test_unsettled_signs_are_printed(tmp_path, monkeypatch):
    monkeypatch.setattr(simultaneous_module, "MAX_SIGN_ITERATIONS", 1)
    traj = tmp_path / "traj.csv"
    lines = (PAPER.parent / "paper-3dof-reach.csv").read_text().splitlines()[:400]
    traj.write_text("\n".join(lines) + "\n")
    r = run("analyze", PAPER, traj, "--out", tmp_path / "out", "--method", "simultaneous",
            "--no-plots")
    assert r.exit_code == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["residuals"]["sign_inconsistent_samples"] > 0
    said = _flat(r.stdout + r.stderr).replace(_flat(str(tmp_path)), "")
    assert re.search(r"sign.?(in)?consistent", said, re.I), said


# ---------------------------------------------------------------- near-singular geometry
def retooth(text: str, mech, pair: str, teeth: tuple[int, int]) -> str:
    """``text`` with the external pair's teeth changed and its contact point moved along
    the line of centres to the exact pitch point of the new ratio (carrier frame)."""
    gs = mech.gears
    u = gs.names.index(pair)
    assert gs.kind[u] == "external"
    point, x = gs.contact_in_carrier[u], gs.mesh_rot_in_carrier[u][:, 0]
    centre_j = point - gs.radius_j[u] * x
    distance = gs.radius_j[u] + gs.radius_k[u]
    nj, nk = teeth
    new_point = centre_j + distance * nj / (nj + nk) * x
    line = next(l for l in text.splitlines() if l.strip().startswith(pair + ":"))
    new = re.sub(r"teeth: \[[^]]*\]", f"teeth: [{nj}, {nk}]", line)
    new = re.sub(r"contact: \[[^]]*\]",
                 "contact: [" + ", ".join(f"{v:.15g}" for v in new_point) + "]", new)
    return text.replace(line, new)


def tiny_pinion(tmp_path):
    """spur-1dof with a 0.1 mm pinion (1 tooth against 900)."""
    text = SPUR.read_text()
    text = text.replace("teeth: [18, 90]", "teeth: [1, 900]").replace(
        "motor:    {parent: base, child: pinion, dh: {a: 0.108,",
        "motor:    {parent: base, child: pinion, dh: {a: 0.0901,")
    path = tmp_path / "tiny-pinion.yaml"
    path.write_text(text)
    return path


def nearly_singular(tmp_path):
    """planar-2dof-idler with two 10000:1 step-up pairs on the elbow's line: the elbow's
    column of the structure matrix shrinks to 1e-8 (condition number ~5e8)."""
    mech = grmtool.load_mechanism(IDLER)
    text = retooth(IDLER.read_text(), mech, "g_d2i", (10000, 1))
    text = retooth(text, mech, "g_if", (10000, 1))
    path = tmp_path / "nearly-singular.yaml"
    path.write_text(text)
    return path


def _flat(s: str) -> str:
    return " ".join(s.split())


NEAR_SINGULAR = {
    "tiny-pitch-radius": (tiny_pinion, [r"gear pair g_pa has a pitch radius of 0\.1 mm"]),
    "nearly-singular-structure-matrix": (nearly_singular, [
        r"the structure matrix is nearly singular \(condition number 5\.2e\+08\)",
        r"gear pair g_d2i has a pitch radius of 0\.01 mm",
        r"the torque-transmission equations \(step 1\) are nearly singular \(condition"
        r" number 1\.\d+e\+09\)"]),
}


@pytest.mark.parametrize("case", list(NEAR_SINGULAR))
def test_near_singular_geometry_warns(tmp_path, case):
    """Near-singular geometry loads, with a warning (the condition number where a matrix
    is nearly singular) in mech.warnings, printed by `grmtool graph` and by `grmtool
    analyze`, recorded in summary.json; the results still balance power."""
    make, patterns = NEAR_SINGULAR[case]
    path = make(tmp_path)
    mech = grmtool.load_mechanism(path)
    for pattern in patterns:
        assert any(re.fullmatch(pattern, w) for w in mech.warnings), (pattern, mech.warnings)
    r = run("graph", path)
    assert r.exit_code == 0, r.stderr
    for pattern in patterns:
        assert re.search("warning: " + pattern, _flat(r.stdout)), (pattern, r.stdout[-800:])
    n = mech.n_primary
    t = np.linspace(0.0, 0.5, 51)
    th = 0.2 * np.sin(np.outer(t, np.arange(1, n + 1)))
    thd = 0.2 * np.arange(1, n + 1) * np.cos(np.outer(t, np.arange(1, n + 1)))
    thdd = -0.2 * np.arange(1, n + 1) ** 2 * np.sin(np.outer(t, np.arange(1, n + 1)))
    traj = tmp_path / "traj.csv"
    grmtool.trajectory.write_trajectory_csv(
        grmtool.trajectory.trajectory_from_arrays(t, th, thd, thdd), traj,
        mech.primary_joint_names)
    r = run("analyze", path, traj, "--out", tmp_path / "out", "--no-plots")
    assert r.exit_code == 0, r.stderr
    for pattern in patterns:
        assert re.search("warning: " + pattern, _flat(r.stdout)), (pattern, r.stdout[-800:])
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["warnings"] == list(mech.warnings)
    assert summary["residuals"]["power_residual_relative"] < 1e-6


def test_well_conditioned_mechanisms_do_not_warn():
    for path in sorted(MECH_DIR.glob("*.yaml")):
        if "sweep" in path.name:
            continue
        assert grmtool.load_mechanism(path).warnings == (), path.name
