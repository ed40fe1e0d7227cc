"""Joints placed by URDF-style ``origin``/``axis`` (docs/formats.md, "Joint frames").

1. Every shipped mechanism rewritten by :func:`dh_to_origin_axis` gives the same results
   as written with D-H (1e-12 of each output group's peak), on every engine.
2. Random serial arms and geared mechanisms written directly with random origins, rpy
   and axes (no D-H anywhere) equal Pinocchio's rnea on a model built from URDF's
   meaning by tests/crosscheck/pin_tree.py (rpy through pin.rpy.rpyToMatrix).
3. The loader's messages for the new keys.
"""
from __future__ import annotations

import numpy as np
import pytest
import yaml

import grmtool
from grmtool.errors import MechanismError
from grmtool.interop.convert import dh_to_origin_axis
from grmtool.model.compile import compile_mechanism
from grmtool.analysis.results import output_arrays
from grmtool.schema import parse_spec
from kernel_sets import tier

from .pin_tree import build_tree, mechanism_files, random_motion

MECHS = mechanism_files()


def _group_error(a, b) -> dict[str, float]:
    """max |a - b| over each output group, relative to the group's peak |b|."""
    out = {}
    for key, x in output_arrays(a).items():
        y = output_arrays(b)[key]
        peak = float(np.abs(y).max()) if y.size else 0.0
        out[key] = float(np.abs(x - y).max() / peak) if peak > 0 else float(np.abs(x).max(initial=0))
    return out


def _cases():
    # numpy on every mechanism; the topology kernel (two compiles per mechanism here: the
    # rewritten frames are another topology source) on the bevel wrist, on the others in
    # the exhaustive run (tests/kernel_sets.py)
    for path in MECHS:
        yield pytest.param(path, "numpy", id=f"numpy-{path.stem}")
        yield pytest.param(path, "compiled", id=f"compiled-{path.stem}",
                           marks=(pytest.mark.slow,) + tier(path.stem, ("bendix-wrist",)))


@pytest.mark.parametrize("path, engine", list(_cases()))
def test_origin_axis_rewrite_gives_same_results(path, engine):
    raw = yaml.safe_load(path.read_text())
    new = dh_to_origin_axis(raw)
    assert all("dh" not in j and "axis" in j for j in new["joints"].values())
    m_dh = compile_mechanism(parse_spec(raw))
    m_ax = compile_mechanism(parse_spec(new))
    np.testing.assert_allclose(m_ax.A, m_dh.A, rtol=0, atol=1e-12)
    rng = np.random.default_rng(7)
    theta, theta_d, theta_dd = random_motion(rng, 40, m_dh.n_primary)
    r_dh = grmtool.inverse_dynamics(m_dh, theta, theta_d, theta_dd, engine=engine)
    r_ax = grmtool.inverse_dynamics(m_ax, theta, theta_d, theta_dd, engine=engine)
    err = _group_error(r_ax, r_dh)
    assert max(err.values()) <= 1e-12, err
    for key in ("kinetic_energy", "potential_energy"):
        want = getattr(r_dh, key)
        assert np.abs(getattr(r_ax, key) - want).max() <= 1e-12 * max(np.abs(want).max(), 1.0)


def _unit(rng) -> list[float]:
    v = rng.normal(size=3)
    return [float(x) for x in v / np.linalg.norm(v)]


def _random_urdf_arm(rng, n: int, unit: str) -> dict:
    """An n-dof arm with random origins (xyz, rpy) and axes, every joint driven."""
    k = 180.0 / np.pi if unit == "deg" else 1.0
    links, joints, prev = {"base": {}}, {}, "base"
    for i in range(1, n + 1):
        name = f"l{i}"
        a, b, c = rng.uniform(1e-3, 2e-2, 3)
        R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        I = R @ np.diag([b + c, a + c, a + b]) @ R.T
        links[name] = {"mass": float(rng.uniform(0.3, 3.0)),
                       "com": [float(x) for x in rng.uniform(-0.1, 0.1, 3)],
                       "inertia": {"xx": float(I[0, 0]), "yy": float(I[1, 1]), "zz": float(I[2, 2]),
                                   "xy": float(I[0, 1]), "xz": float(I[0, 2]), "yz": float(I[1, 2])}}
        axis = _unit(rng)
        if i == n:                        # the end effector's x is perpendicular to its axis
            axis = [0.0] + [float(x) for x in np.array(axis[1:]) / np.linalg.norm(axis[1:])]
        joints[f"q{i}"] = {"parent": prev, "child": name,
                           "origin": {"xyz": [float(x) for x in rng.uniform(-0.3, 0.3, 3)],
                                      "rpy": [float(x) * k for x in rng.uniform(-3.0, 3.0, 3)]},
                           "axis": axis}
        prev = name
    g = rng.normal(size=3)
    return {"name": "urdf-arm", "angle_unit": unit,
            "gravity": [float(x) for x in 9.81 * g / np.linalg.norm(g)], "base": "base",
            "end_effector": prev, "links": links, "joints": joints,
            "actuators": {f"M{i}": {"joint": f"q{i}"} for i in range(1, n + 1)},
            "payload": {"mass": 1.0, "com": [0.01, 0.02, 0.03],
                        "inertia": {"xx": 0.01, "yy": 0.02, "zz": 0.015}},
            "load": {"force": [1.0, -2.0, 3.0], "moment": [0.1, 0.2, -0.3],
                     "point": [0.02, 0.0, 0.05]}}


@pytest.mark.parametrize("seed,n,unit", [(0, 3, "rad"), (1, 5, "deg"), (2, 6, "rad")])
def test_random_origin_axis_arm_equals_rnea(seed, n, unit):
    rng = np.random.default_rng(300 + seed)
    raw = _random_urdf_arm(rng, n, unit)
    mech = compile_mechanism(parse_spec(raw))
    tree = build_tree(raw)
    names = tree.primary_joints
    theta, theta_d, theta_dd = random_motion(rng, 10, n)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, engine="numpy")
    tau = np.array([tree.rnea(names, theta[s], theta_d[s], theta_dd[s], tree.load_fext())
                    for s in range(len(theta))])
    scale = np.abs(tau).max()
    for i in range(n):
        err = np.abs(res.motor_torque[f"M{i + 1}"] - tau[:, i]).max()
        assert err <= 1e-10 * scale, f"M{i + 1}: {err:.3e} of {scale:.3e}"
    # the joint reaction is the force Pinocchio's parent transmits to the child, in the
    # joint frame of the documented rule (pin_tree.Tree.joint_frame_rotation)
    for s in range(len(theta)):
        tree.rnea(names, theta[s], theta_d[s], theta_dd[s], tree.load_fext())
        for i, j in enumerate(names):
            f = tree.data.f[tree.joint_id[j]]
            R = tree.joint_frame_rotation(j, theta[s, i])
            np.testing.assert_allclose(res.joint_force[s, i], R @ f.linear, rtol=0,
                                       atol=1e-10 * np.abs(f.linear).max())
            np.testing.assert_allclose(res.joint_moment[s, i], (R @ f.angular)[:2], rtol=0,
                                       atol=1e-10 * scale)


def test_geared_mechanism_in_origin_axis_form_equals_tree_dynamics():
    """A geared mechanism rewritten, then turned by a random rigid motion of each primary
    link's file frame, still gives xi = A^-T G^T tau_tree from Pinocchio."""
    path = next(p for p in MECHS if p.stem == "paper-3dof")
    raw = dh_to_origin_axis(yaml.safe_load(path.read_text()))
    mech = compile_mechanism(parse_spec(raw))
    tree = build_tree(raw)
    rng = np.random.default_rng(5)
    theta, theta_d, theta_dd = random_motion(rng, 10, mech.n_primary)
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, engine="numpy")
    G = mech.G
    names = list(mech.joint_names)
    for s in range(len(theta)):
        tau = tree.rnea(names, theta[s] @ G.T, theta_d[s] @ G.T, theta_dd[s] @ G.T)
        xi = np.linalg.solve(mech.A, G.T @ tau)
        got = np.array([res.motor_torque[a][s] for a in mech.actuator_names])
        np.testing.assert_allclose(got, xi, rtol=0, atol=1e-10 * np.abs(xi).max())


@pytest.mark.parametrize("edit,key,words", [
    ({"dh": {"a": 0.1}, "origin": {"xyz": [0, 0, 0]}, "axis": [0, 0, 1]}, "joints.waist",
     "either by dh or by origin and axis"),
    ({"origin": {"xyz": [0, 0, 0.4]}}, "joints.waist", "needs its axis"),
    ({"origin": {"xyz": [0, 0, 0.4]}, "axis": [0, 0, 0]}, "joints.waist", "non-zero"),
])
def test_joint_placement_errors(edit, key, words):
    raw = yaml.safe_load(next(p for p in MECHS if p.stem == "paper-3dof").read_text())
    j = raw["joints"]["waist"]
    j.pop("dh")
    j.update(edit)
    with pytest.raises(MechanismError) as exc:
        compile_mechanism(parse_spec(raw))
    assert key in str(exc.value) and words in str(exc.value)


def test_end_effector_x_must_be_perpendicular_to_its_axis():
    raw = dh_to_origin_axis(yaml.safe_load(next(p for p in MECHS if p.stem == "paper-3dof").read_text()))
    raw["joints"]["elbow"]["axis"] = [1.0, 0.0, 1.0]
    with pytest.raises(MechanismError) as exc:
        compile_mechanism(parse_spec(raw))
    assert "joints.elbow.axis" in str(exc.value) and "perpendicular" in str(exc.value)


def test_graph_shows_contact_points_in_the_file_frames():
    from grmtool.view.graphview import graph_data
    path = next(p for p in MECHS if p.stem == "paper-3dof")
    raw = yaml.safe_load(path.read_text())
    new = dh_to_origin_axis(raw)
    g_new = graph_data(compile_mechanism(parse_spec(new)))["gear_pairs"]
    for name, gear in new["gears"].items():
        np.testing.assert_allclose(g_new[name]["contact_typed"], gear["contact"], atol=1e-15)
    # the exact pitch points are the same physical points: moved by the same distance
    g_dh = graph_data(compile_mechanism(parse_spec(raw)))["gear_pairs"]
    for name in raw["gears"]:
        assert abs(g_new[name]["contact_moved"] - g_dh[name]["contact_moved"]) < 1e-12


def _closed(raw: dict, chosen: set[str]) -> set[str]:
    """``chosen`` plus every joint hanging on a primary link whose joint is chosen (a dh
    joint may not stay dh on a link whose frame the rewrite moves)."""
    joint_of = {j["child"]: n for n, j in raw["joints"].items()}
    out = set(chosen)
    changed = True
    while changed:
        changed = False
        for name, j in raw["joints"].items():
            pj = joint_of.get(j["parent"])
            if name not in out and pj in out:
                out.add(name)
                changed = True
    return out


#: the shipped files with D-H joints to convert (an imported file is origin/axis already)
DH_MECHS = [p for p in MECHS
            if any("dh" in j for j in yaml.safe_load(p.read_text())["joints"].values())]


@pytest.mark.parametrize("path", DH_MECHS, ids=[p.stem for p in DH_MECHS])
def test_files_mixing_both_forms_give_the_same_results(path):
    raw = yaml.safe_load(path.read_text())
    m_dh = compile_mechanism(parse_spec(raw))
    rng = np.random.default_rng(17)
    theta, theta_d, theta_dd = random_motion(rng, 20, m_dh.n_primary)
    r_dh = grmtool.inverse_dynamics(m_dh, theta, theta_d, theta_dd, engine="numpy")
    names = list(raw["joints"])
    subsets = {frozenset(_closed(raw, {n})) for n in names}      # each joint and what hangs on it
    subsets = [c for c in subsets if len(c) < len(names)]
    assert subsets, "no file mixing both forms was tried"
    for chosen in subsets:
        mixed = dh_to_origin_axis(raw, joints=chosen)
        assert {n for n, j in mixed["joints"].items() if "axis" in j} == chosen
        m = compile_mechanism(parse_spec(mixed))
        err = _group_error(grmtool.inverse_dynamics(m, theta, theta_d, theta_dd, engine="numpy"), r_dh)
        assert max(err.values()) <= 1e-12, (sorted(chosen), err)
