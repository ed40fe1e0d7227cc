"""Reducers (strain-wave, cycloidal) against oracles that share no code with them:

- the same machine described two ways: a reducer of ratio N whose input link carries the
  inertia J gives the motor torques of a spur pair of ratio e = 1/N with J on the pinion
  (massless input sides, so that only the spin and the gyroscopic terms enter, which are
  the same on parallel axes);
- the power balance and the simultaneous method (its own balance equations, with the
  reducer's torque triple as unknowns) on a mechanism mixing reducers, spur and bevel
  gears, and a reducer whose housing moves (and one whose output carries the housing);
- statics through the structure matrix: at rest, A xi = tau (the tree torques of gravity
  by Pinocchio's RNEA on the spanning tree);
- the torque triple sums to zero and the output/input torques are in the ratio -N.
"""
from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

import grmtool
from grmtool.schema import parse_spec
from grmtool.model.compile import compile_mechanism

from .pin_tree import build_tree, random_motion

# a spatial 3-dof arm: waist (z up), shoulder and elbow horizontal; massless input sides
ARM = {
    "name": "reducer-twin", "angle_unit": "deg", "gravity": [0, 0, -9.81],
    "base": "base", "end_effector": "fore",
    "links": {
        "base": {},
        "column": {"mass": 5.0, "com": [0, -0.1, 0], "inertia": {"xx": 0.05, "yy": 0.02, "zz": 0.05}},
        "upper": {"mass": 3.0, "com": [-0.2, 0, 0.01], "inertia": {"xx": 0.004, "yy": 0.04, "zz": 0.041, "xy": 0.001}},
        "fore": {"mass": 1.5, "com": [-0.15, 0.01, 0], "inertia": {"xx": 0.002, "yy": 0.012, "zz": 0.013}},
        "in_w": {"mass": 0.0, "com": [0, 0, 0], "inertia": {"axial": 2.0e-4, "transverse": 3.0e-4}},
        "in_s": {"mass": 0.0, "com": [0, 0, 0], "inertia": {"axial": 1.5e-4, "transverse": 2.5e-4}},
        "in_e": {"mass": 0.0, "com": [0, 0, 0], "inertia": {"axial": 6.0e-5, "transverse": 1.0e-4}},
    },
    "joints": {
        "waist": {"parent": "base", "child": "column", "dh": {"a": 0, "alpha": 90, "d": 0.3, "theta": 0}},
        "shoulder": {"parent": "column", "child": "upper", "dh": {"a": 0.4, "alpha": 0, "d": 0, "theta": 0}},
        "elbow": {"parent": "upper", "child": "fore", "dh": {"a": 0.3, "alpha": 0, "d": 0, "theta": 0}},
    },
    "actuators": {"Mw": {"joint": "jw"}, "Ms": {"joint": "js"}, "Me": {"joint": "je"}},
}
RATIOS = {"w": -59.0, "s": -100.0, "e": 80.0}
HOUSING = {"w": ("base", "column"), "s": ("column", "upper"), "e": ("upper", "fore")}


def _with_reducers() -> dict:
    raw = copy.deepcopy(ARM)
    d = {"w": 0.1, "s": 0.08, "e": -0.05}
    for k, (housing, out) in HOUSING.items():
        raw["joints"][f"j{k}"] = {"parent": housing, "child": f"in_{k}",
                                 "dh": {"a": 0, "alpha": 0, "d": d[k], "theta": 0}}
    raw["reducers"] = {f"r{k}": {"input": f"in_{k}", "output": out, "housing": housing,
                                 "ratio": RATIOS[k], "kind": "strain_wave"}
                       for k, (housing, out) in HOUSING.items()}
    return raw


def _with_spur_pairs() -> dict:
    """The same machine with each input side a pinion off the axis meshing with a gear on
    the output link (carrier: the housing); e = 1/N. An internal pair for N > 0."""
    raw = copy.deepcopy(ARM)
    raw["gears"] = {}
    for k, (housing, out) in HOUSING.items():
        N = RATIOS[k]
        z_p = 20
        z_g = int(round(abs(N) * z_p))
        internal = N > 0
        r_p = 0.0005 * z_p           # module 1 mm
        r_g = 0.0005 * z_g
        dist = r_g - r_p if internal else r_g + r_p
        raw["joints"][f"j{k}"] = {"parent": housing, "child": f"in_{k}",
                                 "dh": {"a": dist, "alpha": 0, "d": -0.02, "theta": 0}}
        # the pinion axis is at x = dist in the housing frame (theta = 0): the contact is on
        # the line of centres, at the gear's pitch circle
        contact = [r_g, 0, -0.02] if not internal else [dist + r_p, 0, -0.02]
        raw["gears"][f"g{k}"] = {"links": [f"in_{k}", out], "teeth": [z_p, z_g],
                                 "carrier": housing, "contact": contact}
    return raw


def _load(raw):
    return compile_mechanism(parse_spec(raw))


def test_reducer_equals_spur_pair_of_the_same_ratio_and_inertia():
    red, spur = _load(_with_reducers()), _load(_with_spur_pairs())
    np.testing.assert_allclose(red.A, spur.A, rtol=1e-12)
    np.testing.assert_allclose(np.diag(red.A), [RATIOS[k] for k in "wse"], rtol=1e-12)
    rng = np.random.default_rng(5)
    theta, theta_d, theta_dd = random_motion(rng, 50, 3)
    a = grmtool.inverse_dynamics(red, theta, theta_d, theta_dd, engine="numpy")
    b = grmtool.inverse_dynamics(spur, theta, theta_d, theta_dd, engine="numpy")
    peak = np.abs(b.motor_torque.array).max()
    assert peak > 0.05
    np.testing.assert_allclose(a.motor_torque.array, b.motor_torque.array, rtol=0,
                               atol=1e-12 * peak)
    # the output torque is the gear's tangential force times its pitch radius (the output
    # link's balance about its joint is the same equation in both descriptions)
    for u, k in enumerate("wse"):
        g = spur.gears
        torque_on_gear = b.tangential.array[:, u] * g.radius_k[u]
        out = a.reducer_torque.array[:, u]
        np.testing.assert_allclose(np.abs(out), np.abs(torque_on_gear), rtol=0,
                                   atol=1e-10 * np.abs(out).max())


def _mixed() -> dict:
    """Reducers mixed with a spur pair: a waist reducer (housing the base), the shoulder
    spur pair, and an elbow reducer whose housing is the outboard link: housing 'fore'
    (the motor rides on the forearm, coaxial with the elbow; frame 3 is at the forearm's
    tip, so its input joint sits at a = -0.3), output 'upper'."""
    raw = _with_reducers()
    spur = _with_spur_pairs()
    raw["joints"]["js"] = spur["joints"]["js"]
    raw["gears"] = {"gs": spur["gears"]["gs"]}
    del raw["reducers"]["rs"]
    # elbow: the input side on the forearm, coaxial with the elbow; housing fore, output upper
    raw["joints"]["je"] = {"parent": "fore", "child": "in_e",
                           "dh": {"a": -0.3, "alpha": 0, "d": 0.04, "theta": 0}}
    raw["links"]["in_e"]["mass"] = 0.4
    raw["reducers"]["re"] = {"input": "in_e", "output": "upper", "housing": "fore",
                             "ratio": -50.0, "kind": "cycloidal"}
    return raw


def test_mixed_mechanism_power_and_simultaneous():
    raw = _mixed()
    mech = _load(raw)
    assert mech.reducers.count == 2 and mech.gears.count == 1
    rng = np.random.default_rng(9)
    theta, theta_d, theta_dd = random_motion(rng, 40, 3)
    lf, lm = rng.normal(0, 10, (40, 3)), rng.normal(0, 1, (40, 3))
    a = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf, load_moment=lm,
                                 method="two-step")
    b = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf, load_moment=lm,
                                 method="simultaneous")
    for name in ("motor_torque", "tangential", "reducer_torque"):
        x, y = getattr(a, name).array, getattr(b, name).array
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-9 * np.abs(y).max())
    for x, y in ((a.joint_force, b.joint_force), (a.joint_moment, b.joint_moment)):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-9 * np.abs(y).max())
    for r in (a, b):
        p = np.abs(r.motor_power.array).max()
        assert np.abs(r.power_residual).max() < 1e-9 * p
    # the elbow's motor rides on the forearm, the reducer's output is the upper arm: the
    # elbow rotation seen from the housing is -elbow, so the input turns -N x (-elbow)
    assert np.isclose(mech.A[2, 2], 50.0)


def test_statics_through_the_structure_matrix():
    """At rest A xi = tau_chain (the primary joints' gravity torques): from Pinocchio's
    RNEA on the spanning tree, mapped by G^T (virtual work)."""
    for raw in (_with_reducers(), _mixed()):
        mech = _load(raw)
        tree = build_tree(raw)
        rng = np.random.default_rng(11)
        theta = rng.uniform(-np.pi, np.pi, (10, 3))
        zero = np.zeros_like(theta)
        res = grmtool.inverse_dynamics(mech, theta, zero, zero)
        for s in range(10):
            q = mech.G @ theta[s]
            tau = tree.rnea(mech.joint_names, q, np.zeros_like(q), np.zeros_like(q))
            np.testing.assert_allclose(mech.A @ res.motor_torque.array[s], mech.G.T @ tau,
                                       rtol=0, atol=1e-10 * np.abs(tau).max())


def test_torque_triple_and_table():
    from grmtool.dynamics.reducers import reducer_table
    mech = _load(_mixed())
    rng = np.random.default_rng(13)
    theta, theta_d, theta_dd = random_motion(rng, 20, 3)
    r = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    tab = reducer_table(mech, r.reducer_torque.array, r.joint_rate)
    rs = mech.reducers
    np.testing.assert_allclose(tab["input_torque"] * rs.ratio, -tab["output_torque"], rtol=1e-14)
    # coaxial, same sense: the housing takes -(T_out + T_in)
    np.testing.assert_allclose(tab["housing_torque"], -(tab["output_torque"] + tab["input_torque"]),
                               rtol=0, atol=1e-12 * np.abs(tab["output_torque"]).max())
    # the input turns N times the output, relative to the housing; no net power
    np.testing.assert_allclose(tab["input_speed"], rs.ratio * tab["output_speed"], rtol=1e-12)
    p = tab["input_torque"] * tab["input_speed"] + tab["output_torque"] * tab["output_speed"]
    assert np.abs(p).max() < 1e-10 * np.abs(tab["output_torque"] * tab["output_speed"]).max()


def test_step1_matrix_holds_at_every_pose():
    """K is computed at the reference pose: the two-step solve must still satisfy every
    joint's balance at random poses, which the simultaneous agreement above shows; here
    also the constant K against the per-sample right-hand side."""
    from grmtool.dynamics.kinematics import inertia_wrenches, link_motion
    from grmtool.dynamics.two_step import applied_wrench_about_origin, step1_rhs
    mech = _load(_mixed())
    rng = np.random.default_rng(17)
    theta, theta_d, theta_dd = random_motion(rng, 25, 3)
    sim = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, method="simultaneous")
    motion = link_motion(mech, theta, theta_d, theta_dd)
    f, n = inertia_wrenches(mech, motion)
    rhs = step1_rhs(mech, motion, *applied_wrench_about_origin(mech, motion, f, n))
    x = np.concatenate([sim.tangential.array, sim.motor_torque.array, sim.reducer_torque.array], axis=1)
    np.testing.assert_allclose(x @ mech.step1_matrix.T, rhs, rtol=0, atol=1e-9 * np.abs(rhs).max())
