"""grmtool export: every shipped mechanism as URDF (read by Pinocchio's own parser) and
MJCF (read by MuJoCo).

URDF: pin.buildModelFromUrdf of the exported file, its rnea on the tree motion
(q, q̇, q̈ = G θ, G θ̇, G θ̈) equals the spanning-tree torques of the independent
pin_tree model built from the YAML (1e-12 of peak), and A^{-1} Gᵀ τ_tree from it equals
grmtool's motor torques (spec check 5). MJCF: MuJoCo's body poses at random joint angles
equal grmtool's kinematics (1e-12), and the gear couplings are equality constraints.
"""
from __future__ import annotations

import numpy as np
import pytest

import grmtool
from grmtool.dynamics.kinematics import link_motion
from grmtool.interop.export import link_frames_in_joint, to_mjcf, to_urdf

from .pin_tree import build_tree, mechanism_files, random_motion

pin = pytest.importorskip("pinocchio")
MECHS = mechanism_files()
IDS = [p.stem for p in MECHS]


def _pin_q(model, names, values) -> np.ndarray:
    """Configuration vector for joint angles by name (continuous joints hold cos, sin)."""
    q = pin.neutral(model)
    for name, v in zip(names, values):
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:
            q[j.idx_q:j.idx_q + 2] = [np.cos(v), np.sin(v)]
        else:
            q[j.idx_q] = v
    return q


def _pin_v(model, names, values) -> np.ndarray:
    v = np.zeros(model.nv)
    for name, x in zip(names, values):
        v[model.joints[model.getJointId(name)].idx_v] = x
    return v


@pytest.mark.parametrize("path", MECHS, ids=IDS)
def test_urdf_export_loads_in_pinocchio_with_tree_torques(path, tmp_path):
    mech = grmtool.load_mechanism(path)
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(to_urdf(mech), encoding="utf-8")
    model = pin.buildModelFromUrdf(str(urdf))
    model.gravity = pin.Motion(np.asarray(mech.gravity), np.zeros(3))
    data = model.createData()
    names = list(mech.joint_names)
    assert model.nv == len(names)
    oracle = build_tree(path)
    rng = np.random.default_rng(11)
    theta, theta_d, theta_dd = random_motion(rng, 12, mech.n_primary)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, engine="numpy")
    G = mech.G
    for s in range(len(theta)):
        q, v, a = theta[s] @ G.T, theta_d[s] @ G.T, theta_dd[s] @ G.T
        tau_pin = pin.rnea(model, data, _pin_q(model, names, q), _pin_v(model, names, v),
                           _pin_v(model, names, a))
        tau = np.array([tau_pin[model.joints[model.getJointId(n)].idx_v] for n in names])
        want = oracle.rnea(names, q, v, a)
        np.testing.assert_allclose(tau, want, rtol=0, atol=1e-12 * np.abs(want).max())
        xi = np.linalg.solve(mech.A, G.T @ tau)
        got = np.array([res.motor_torque[x][s] for x in mech.actuator_names])
        np.testing.assert_allclose(got, xi, rtol=0, atol=1e-10 * np.abs(xi).max())


def test_urdf_mimic_carries_single_joint_couplings(tmp_path):
    import xml.etree.ElementTree as ET
    mech = grmtool.load_mechanism(next(p for p in MECHS if p.stem == "paper-3dof"))
    root = ET.fromstring(to_urdf(mech))
    mimics = {j.get("name"): j.find("mimic") for j in root.iter("joint")}
    n = mech.n_primary
    for s in range(n, len(mech.joint_names)):
        row = mech.G[s]
        nz = np.flatnonzero(np.abs(row) > 1e-14 * np.abs(row).max())
        m = mimics[mech.joint_names[s]]
        if len(nz) == 1:
            assert m.get("joint") == mech.joint_names[nz[0]]
            assert float(m.get("multiplier")) == pytest.approx(row[nz[0]], rel=1e-15)
        else:
            assert m is None


def test_urdf_differential_is_said_to_be_lost():
    mech = grmtool.load_mechanism(next(p for p in MECHS if p.stem == "bendix-wrist"))
    text = to_urdf(mech)
    several = [s for s in range(mech.n_primary, len(mech.joint_names))
               if np.count_nonzero(np.abs(mech.G[s]) > 1e-14 * np.abs(mech.G[s]).max()) > 1]
    assert several, "the Bendix wrist has a differential"
    for s in several:
        assert f"gear coupling {mech.joint_names[s]} =" in text
        assert "not written" in text


@pytest.mark.parametrize("path", MECHS, ids=IDS)
def test_mjcf_export_body_poses_equal_grmtool_kinematics(path, tmp_path):
    mujoco = pytest.importorskip("mujoco")
    mech = grmtool.load_mechanism(path)
    f = tmp_path / "robot.xml"
    f.write_text(to_mjcf(mech), encoding="utf-8")
    model = mujoco.MjModel.from_xml_path(str(f))
    data = mujoco.MjData(model)
    names = list(mech.joint_names)
    rng = np.random.default_rng(13)
    theta, theta_d, theta_dd = random_motion(rng, 10, mech.n_primary)
    motion = link_motion(mech, theta, theta_d, theta_dd)
    C = link_frames_in_joint(mech)
    n = mech.n_primary
    for s in range(len(theta)):
        q = theta[s] @ mech.G.T
        for name, x in zip(names, q):
            data.qpos[model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)]] = x
        mujoco.mj_kinematics(model, data)
        # the coupled angles satisfy every equality constraint
        mujoco.mj_forward(model, data)
        if model.neq:
            assert np.abs(data.efc_pos[data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY]).max() < 1e-12
        for i in range(1, mech.n_links):
            b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, mech.link_names[i])
            R_b = data.xmat[b].reshape(3, 3)
            p_b = data.xpos[b]
            if i <= n:          # internal frame = body frame * C_i
                R_want = R_b @ C[i][:3, :3]
                p_want = p_b + R_b @ C[i][:3, 3]
                np.testing.assert_allclose(R_want, motion.rot[s, i], rtol=0, atol=1e-12)
            else:               # a secondary frame does not spin: body = frame j * Rz(q_j)
                c, sn = np.cos(q[i - 1]), np.sin(q[i - 1])
                Rz = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1.0]])
                np.testing.assert_allclose(R_b, motion.rot[s, i] @ Rz, rtol=0, atol=1e-12)
                p_want = p_b
            scale = max(1.0, float(np.abs(motion.origin[s]).max()))
            np.testing.assert_allclose(p_want, motion.origin[s, i], rtol=0, atol=1e-12 * scale)


def test_mjcf_gives_massless_links_a_bound_mujoco_accepts(tmp_path):
    """A link without mass (allowed in a mechanism) would be refused by MuJoCo: the export
    sets the compiler's mass bound and names the link in a comment."""
    mujoco = pytest.importorskip("mujoco")
    import yaml
    from grmtool.model.compile import compile_mechanism
    from grmtool.schema import parse_spec
    path = next(p for p in MECHS if p.stem == "paper-3dof")
    raw = yaml.safe_load(path.read_text())
    raw["links"]["m6"] = {}
    mech = compile_mechanism(parse_spec(raw))
    text = to_mjcf(mech)
    assert "massless in the mechanism" in text and "m6" in text
    model = mujoco.MjModel.from_xml_string(text)
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "m6")
    assert 0 < model.body_mass[b] <= 1e-9
    # the other bodies keep their exact masses
    for i, name in enumerate(mech.link_names[1:], start=1):
        if name != "m6":
            bi = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            assert model.body_mass[bi] == pytest.approx(mech.mass[i], rel=1e-15)
