"""grmtool against Pinocchio (spec section 10, checks 4 and 5, plus the mesh kinematics
and a full wrench balance of the spanning tree).

The oracle model is built from the raw YAML by :mod:`pin_tree`; from grmtool only the
public results and the compiled G, contact points and index lists are used (and those
are themselves checked here: G by the mesh velocities, A against the rows of G).
"""
from __future__ import annotations

import numpy as np
import pytest

import grmtool

from .pin_tree import (build_tree, column_mismatch, mechanism_files, pressure_angle,
                       random_motion, with_random_load, write_yaml)

MECHS = mechanism_files()
MECH_IDS = [p.stem for p in MECHS]
N_SAMPLES = 20


def _peak(x, axis=0):
    return np.abs(x).max(axis=axis)


# ---- helpers ---------------------------------------------------------------------------

def _random_inertia(rng) -> dict:
    """A random physically valid inertia tensor (triangle inequalities hold by
    construction: principal moments from non-negative second moments a, b, c)."""
    a, b, c = rng.uniform(1e-4, 2e-2, 3)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    I = R @ np.diag([b + c, a + c, a + b]) @ R.T
    return {"xx": float(I[0, 0]), "yy": float(I[1, 1]), "zz": float(I[2, 2]),
            "xy": float(I[0, 1]), "xz": float(I[0, 2]), "yz": float(I[1, 2])}


def _random_arm(rng, n: int, unit: str) -> dict:
    """A random n-dof serial arm, every joint driven directly, with payload and load."""
    k = 1.0 if unit == "deg" else np.pi / 180.0
    links = {"base": {}}
    joints = {}
    prev = "base"
    for i in range(1, n + 1):
        name = f"link{i}"
        links[name] = {"mass": float(rng.uniform(0.3, 4.0)),
                       "com": [float(x) for x in rng.uniform(-0.15, 0.15, 3)],
                       "inertia": _random_inertia(rng)}
        alpha = float(rng.choice([0.0, 90.0, -90.0, rng.uniform(-180.0, 180.0)]))
        joints[f"q{i}"] = {"parent": prev, "child": name,
                           "dh": {"a": float(rng.uniform(-0.4, 0.4)), "alpha": alpha * k,
                                  "d": float(rng.uniform(-0.3, 0.3)),
                                  "theta": float(rng.uniform(-180.0, 180.0)) * k},
                           "bearing": {"offset": float(rng.uniform(-0.05, 0.05))}}
        prev = name
    order = rng.permutation(n)            # actuators in a shuffled file order
    actuators = {f"M{i + 1}": {"joint": f"q{i + 1}"} for i in order}
    g = rng.normal(size=3)
    raw = {"name": "random-arm", "angle_unit": unit,
           "gravity": [float(x) for x in 9.81 * g / np.linalg.norm(g)],
           "base": "base", "end_effector": prev, "links": links, "joints": joints,
           "actuators": actuators,
           "payload": {"mass": float(rng.uniform(0.5, 3.0)),
                       "com": [float(x) for x in rng.uniform(-0.1, 0.1, 3)],
                       "inertia": _random_inertia(rng)}}
    if rng.uniform() < 0.5:
        raw["gears"] = {}
    return with_random_load(raw, rng)


def _contact_in_file(mech, u: int) -> np.ndarray:
    """The exact pitch point of pair u in its carrier's frame as the file gives it (the
    compiled one is in the internal frame, which differs for origin/axis joints:
    docs/formats.md "Joint frames")."""
    c = mech.gears.contact_in_carrier[u]
    if mech.frame_in_file is None:
        return c
    E = mech.frame_in_file[mech.gears.carrier[u]]
    return E[:3, :3] @ c + E[:3, 3]


def _tree_motion(mech, theta, theta_d, theta_dd):
    G = mech.G
    return theta @ G.T, theta_d @ G.T, theta_dd @ G.T


def _structure_from_G(mech) -> np.ndarray:
    """A from its definition: actuated joint angles Q = A^T Theta = rows of G."""
    return mech.G[np.asarray(mech.actuator_joint)].T


# ---- 1. no gears: grmtool == Pinocchio rnea --------------------------------------------

@pytest.mark.parametrize("seed,n,unit", [(0, 3, "deg"), (1, 4, "rad"), (2, 5, "deg"),
                                         (3, 6, "rad"), (4, 6, "deg")])
def test_serial_arm_equals_rnea(tmp_path, seed, n, unit):
    rng = np.random.default_rng(100 + seed)
    raw = _random_arm(rng, n, unit)
    path = write_yaml(tmp_path / "arm.yaml", raw)
    mech = grmtool.load_mechanism(path)
    tree = build_tree(raw)
    names = tree.primary_joints
    assert list(mech.joint_names) == names

    N = 8
    theta, theta_d, theta_dd = random_motion(rng, N, n)
    extra_f = rng.normal(0.0, 10.0, (N, 3))
    extra_m = rng.normal(0.0, 1.0, (N, 3))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd,
                                   load_force=extra_f, load_moment=extra_m)

    tau = np.zeros((N, n))
    jf = np.zeros((N, n, 3))
    jm = np.zeros((N, n, 3))
    offsets = np.array([raw["joints"][j]["bearing"]["offset"] for j in names])
    for s in range(N):
        fext = tree.load_fext(extra_f[s], extra_m[s])
        tau[s] = tree.rnea(names, theta[s], theta_d[s], theta_dd[s], fext)
        for i, j in enumerate(names):
            # the spatial force the parent transmits to the child, in the Pinocchio joint
            # frame (= grmtool's joint frame: origin o_{i-1}, z_{i-1}, x_i), about o_{i-1};
            # move the moment to the bearing centre o_{i-1} + offset z.
            f = tree.data.f[tree.joint_id[j]]
            jf[s, i] = f.linear
            jm[s, i] = f.angular - np.cross([0.0, 0.0, offsets[i]], f.linear)

    scale = _peak(tau).max()
    for name, act in raw["actuators"].items():
        i = names.index(act["joint"])
        err = np.abs(res.motor_torque[name] - tau[:, i]).max()
        assert err <= 1e-9 * scale, f"{name}: motor torque differs from rnea by {err:.3e}"
    # the axial component of the transmitted moment is the motor torque itself
    np.testing.assert_allclose(jm[:, :, 2], tau, rtol=0, atol=1e-12 * scale)

    err_f = np.abs(res.joint_force - jf).max()
    err_m = np.abs(res.joint_moment - jm[:, :, :2]).max()
    assert err_f <= 1e-9 * _peak(jf.reshape(N, -1)).max(), f"joint force differs by {err_f:.3e}"
    assert err_m <= 1e-9 * _peak(jm.reshape(N, -1)).max(), f"joint moment differs by {err_m:.3e}"


# ---- 2. every shipped mechanism: xi = A^{-1} G^T tau_tree -----------------------------

def _variant(path, tmp_path, with_load: bool, seed: int):
    """(mechanism, raw) as shipped, or with an added random constant load."""
    tree_raw = build_tree(path).raw
    if not with_load:
        return grmtool.load_mechanism(path), tree_raw
    raw = with_random_load(tree_raw, np.random.default_rng(seed))
    return grmtool.load_mechanism(write_yaml(tmp_path / path.name, raw)), raw


@pytest.mark.parametrize("with_load", [False, True], ids=["as-shipped", "with-load"])
@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_tree_dynamics_maps_to_motors(path, tmp_path, with_load):
    mech, raw = _variant(path, tmp_path, with_load, seed=7)
    tree = build_tree(raw)
    assert list(mech.joint_names[: mech.n_primary]) == tree.primary_joints
    n = mech.n_primary
    A = _structure_from_G(mech)
    np.testing.assert_allclose(mech.A, A, rtol=0, atol=1e-12)

    rng = np.random.default_rng(11)
    theta, theta_d, theta_dd = random_motion(rng, N_SAMPLES, n)
    extra_f = rng.normal(0.0, 10.0, (N_SAMPLES, 3)) if with_load else None
    extra_m = rng.normal(0.0, 1.0, (N_SAMPLES, 3)) if with_load else None
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd,
                                   load_force=extra_f, load_moment=extra_m)
    q, v, a = _tree_motion(mech, theta, theta_d, theta_dd)
    expected = np.zeros((N_SAMPLES, mech.n_actuators))
    for s in range(N_SAMPLES):
        fext = tree.load_fext(None if extra_f is None else extra_f[s],
                              None if extra_m is None else extra_m[s])
        tau_tree = tree.rnea(mech.joint_names, q[s], v[s], a[s], fext)
        expected[s] = np.linalg.solve(A, mech.G.T @ tau_tree)
    scale = _peak(expected).max()
    assert scale > 0
    err = np.abs(res.motor_torque.array - expected).max(axis=0)
    assert (err <= 1e-9 * scale).all(), (
        f"{path.name}: |xi - A^-1 G^T tau_tree| per actuator {dict(zip(mech.actuator_names, err))},"
        f" scale {scale:.3e}")


# ---- 3. mesh kinematics: both gears' material points move together at the pitch point --

@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_mesh_velocities_match(path):
    mech = grmtool.load_mechanism(path)
    tree = build_tree(path)
    gs = mech.gears
    if len(gs.names) == 0:
        pytest.skip("no gears")
    rng = np.random.default_rng(5)
    theta, theta_d, _ = random_motion(rng, N_SAMPLES, mech.n_primary)
    q, v, _ = _tree_motion(mech, theta, theta_d, theta_d)
    vj = np.zeros((N_SAMPLES, len(gs.names), 3))
    vk = np.zeros_like(vj)
    vrel = np.zeros_like(vj)
    for s in range(N_SAMPLES):
        tree.forward(mech.joint_names, q[s], v[s])
        for u in range(len(gs.names)):
            lj, lk, lc = (mech.link_names[i] for i in (gs.link_j[u], gs.link_k[u], gs.carrier[u]))
            p = tree.link_placement(lc).act(_contact_in_file(mech, u))
            vj[s, u] = tree.point_velocity(lj, p)
            vk[s, u] = tree.point_velocity(lk, p)
            vrel[s, u] = vj[s, u] - tree.point_velocity(lc, p)
    for u, name in enumerate(gs.names):
        scale = _peak(vj[:, u].ravel())
        assert _peak(vrel[:, u].ravel()) > 1e-3 * scale, f"{name}: gears do not turn (vacuous)"
        err = np.abs(vj[:, u] - vk[:, u]).max()
        assert err <= 1e-9 * scale, (f"{path.name} {name}: pitch-point velocities of the two gears"
                                     f" differ by {err:.3e} (scale {scale:.3e})")


@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_pitch_point_geometry(path):
    """The exact pitch point: pitch radii in the teeth ratio, within 1 % of the typed
    contact, in the plane of the two axes."""
    mech = grmtool.load_mechanism(path)
    tree = build_tree(path)
    gs = mech.gears
    if len(gs.names) == 0:
        pytest.skip("no gears")
    raw = tree.raw
    tree.forward(mech.joint_names, np.zeros(mech.n_joints))   # file pose: all angles zero
    for u, name in enumerate(gs.names):
        g = raw["gears"][name]
        lj, lk, lc = (mech.link_names[i] for i in (gs.link_j[u], gs.link_k[u], gs.carrier[u]))
        assert [lj, lk, lc] == [*g["links"], g["carrier"]]
        Mc = tree.link_placement(lc)
        p = Mc.act(_contact_in_file(mech, u))
        typed = Mc.act(np.asarray(g["contact"], dtype=float))
        radii = []
        for link in (lj, lk):
            o, z = tree.axis_world(link)
            r = (p - o) - np.dot(p - o, z) * z
            radii.append(np.linalg.norm(r))
        nj, nk = g["teeth"]
        assert radii[0] / radii[1] == pytest.approx(nj / nk, rel=1e-9), name
        assert np.linalg.norm(p - typed) <= 0.01 * min(radii) + 1e-12, name
        (oj, zj), (ok, zk) = tree.axis_world(lj), tree.axis_world(lk)
        normal = np.cross(zj, zk)
        if np.linalg.norm(normal) < 1e-9:             # parallel axes: plane through both
            normal = np.cross(zj, ok - oj)
        normal /= np.linalg.norm(normal)
        assert abs(np.dot(p - oj, normal)) <= 1e-9 * min(radii), f"{name}: off the axes' plane"


# ---- extra: full wrench balance of the tree with grmtool's contact forces ---------------

def _mesh_frame(tree, lj, p):
    """Mesh frame from spec section 2: x from j's gear centre to the pitch point, z along
    j's axis, y = z x x (world)."""
    o, z = tree.axis_world(lj)
    centre = o + np.dot(p - o, z) * z
    x = (p - centre) / np.linalg.norm(p - centre)
    return x, np.cross(z, x), z


@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_contact_forces_balance_tree(path, tmp_path):
    """Apply grmtool's mesh forces (k on j at the pitch point, and the opposite on k) and
    the load to Pinocchio's tree: its joint torques must be the motor torques at actuated
    joints and zero elsewhere, and the force each parent transmits to its child must be
    grmtool's joint reaction (plus the motor torque about the axis)."""
    mech, raw = _variant(path, tmp_path, True, seed=3)
    tree = build_tree(raw)
    gs = mech.gears
    rng = np.random.default_rng(21)
    N = 12
    theta, theta_d, theta_dd = random_motion(rng, N, mech.n_primary)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    q, v, a = _tree_motion(mech, theta, theta_d, theta_dd)
    J = mech.n_joints
    tau = np.zeros((N, J))
    jf = np.zeros((N, J, 3))
    jm = np.zeros((N, J, 3))
    offsets = np.array([((raw["joints"][j].get("bearing") or {}).get("offset", 0.0))
                        for j in mech.joint_names])
    for s in range(N):
        tree.forward(mech.joint_names, q[s])
        fext = tree.load_fext()
        for u in range(len(gs.names)):
            lj, lk, lc = (mech.link_names[i] for i in (gs.link_j[u], gs.link_k[u], gs.carrier[u]))
            p = tree.link_placement(lc).act(_contact_in_file(mech, u))
            x, y, z = _mesh_frame(tree, lj, p)
            F = res.radial.array[s, u] * x + res.tangential.array[s, u] * y + res.axial.array[s, u] * z
            tree.add_point_force(fext, lj, F, p)
            tree.add_point_force(fext, lk, -F, p)
        for r, (rname, red) in enumerate((raw.get("reducers") or {}).items()):
            # output torque T about the output's axis, -T/N about the input's, and the
            # reaction on the housing: the three sum to zero
            T = res.reducer_torque.array[s, r]
            u_out = tree.reducer_axis(red["output"], red["housing"])
            u_in = tree.reducer_axis(red["input"], red["housing"])
            m_out, m_in = T * u_out, -T / float(red["ratio"]) * u_in
            tree.add_couple(fext, red["output"], m_out)
            tree.add_couple(fext, red["input"], m_in)
            tree.add_couple(fext, red["housing"], -(m_out + m_in))
        tau[s] = tree.rnea(mech.joint_names, q[s], v[s], a[s], fext)
        for jj, jname in enumerate(mech.joint_names):
            f = tree.data.f[tree.joint_id[jname]]
            axis = tree.axis_local(jname)
            fl, ml = f.linear, f.angular - np.cross(offsets[jj] * axis, f.linear)
            # grmtool's joint frame: a secondary one is fixed in the carrier (the Pinocchio
            # joint frame has turned by q_j about the axis from it); for origin/axis joints
            # its x follows the documented rule (pin_tree.Tree.joint_frame_rotation)
            R = tree.joint_frame_rotation(jname, q[s, jj])
            fl, ml = R @ fl, R @ ml
            jf[s, jj], jm[s, jj] = fl, ml

    expected_tau = np.zeros((N, J))
    expected_tau[:, np.asarray(mech.actuator_joint)] = res.motor_torque.array
    scale_tau = max(_peak(jm.reshape(N, -1)).max(), _peak(res.motor_torque.array).max())
    err = np.abs(tau - expected_tau).max(axis=0)
    assert (err <= 1e-9 * scale_tau).all(), (
        f"{path.name}: tree torque - motor torque per joint {dict(zip(mech.joint_names, err))}")
    for key, got, want in (("joint_force", res.joint_force, jf),
                           ("joint_moment", res.joint_moment, jm[:, :, :2])):
        rel, w, err_w, peak_w = column_mismatch(got, want)
        jname, comp = mech.joint_names[w // want.shape[2]], "xyz"[w % want.shape[2]]
        assert rel <= 1e-9, (
            f"{path.name}: {key} of {jname} ({comp}) differs from the tree balance by"
            f" {err_w:.3e} (column peak {peak_w:.3e}): rel {rel:.3e}")


@pytest.mark.parametrize("path", MECHS, ids=MECH_IDS)
def test_separating_force_geometry(path):
    """The radial + axial part S of the contact force on j: |S| = tan(phi) |t|, S is
    perpendicular to the pitch line (along the axes for spur gears, apex -> pitch point
    for bevel gears), and it pushes j away from k (towards an external gear's axis, away
    from a ring's)."""
    mech = grmtool.load_mechanism(path)
    tree = build_tree(path)
    gs = mech.gears
    if len(gs.names) == 0:
        pytest.skip("no gears")
    rng = np.random.default_rng(8)
    theta, theta_d, theta_dd = random_motion(rng, 6, mech.n_primary)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    q = theta @ mech.G.T
    for s in range(len(theta)):
        tree.forward(mech.joint_names, q[s])
        for u, name in enumerate(gs.names):
            lj, lk, lc = (mech.link_names[i] for i in (gs.link_j[u], gs.link_k[u], gs.carrier[u]))
            p = tree.link_placement(lc).act(_contact_in_file(mech, u))
            x, _, z = _mesh_frame(tree, lj, p)
            (oj, zj), (ok, zk) = tree.axis_world(lj), tree.axis_world(lk)
            if np.linalg.norm(np.cross(zj, zk)) < 1e-9:
                line = zj
                cj = oj + np.dot(p - oj, zj) * zj
                ck = ok + np.dot(p - ok, zk) * zk
                internal = np.dot(cj - p, ck - p) > 0
                ring_j = internal and np.linalg.norm(p - cj) > np.linalg.norm(p - ck)
            else:
                # apex: the axes' intersection (least squares, exact for intersecting axes)
                M = np.stack([zj, -zk], axis=1)
                st, *_ = np.linalg.lstsq(M, ok - oj, rcond=None)
                apex = oj + st[0] * zj
                assert np.linalg.norm(apex - (ok + st[1] * zk)) < 1e-9, f"{name}: skew axes"
                line = (p - apex) / np.linalg.norm(p - apex)
                ring_j = False
            t = res.tangential.array[s, u]
            S = res.radial.array[s, u] * x + res.axial.array[s, u] * z
            tanphi = np.tan(pressure_angle(tree.raw, name))
            assert np.linalg.norm(S) == pytest.approx(tanphi * abs(t), rel=1e-12, abs=1e-12), name
            assert abs(np.dot(S, line)) <= 1e-12 * abs(t) + 1e-12, f"{name}: S not normal to pitch line"
            assert np.dot(S, x) * (1.0 if ring_j else -1.0) >= 0.0, f"{name}: S points the wrong way"
