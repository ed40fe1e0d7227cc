"""Reducer efficiency (docs/theory.md section 10): the reducer's loss as a couple on its
input (reaction on the housing), against closed forms, the power balance and the
simultaneous method (its own world-frame law)."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from grmtool.analysis import inverse_dynamics
from grmtool.model.compile import compile_mechanism
from grmtool.model.friction import with_friction
from grmtool.schema import load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[2]
N_RATIO = -50.0

# a 1-dof arm swinging about a horizontal axis, driven through one reducer whose input
# (rotor + wave generator, axisymmetric) turns on the base coaxial with the arm's joint
ARM1 = {
    "name": "reducer-1dof", "angle_unit": "deg", "gravity": [0, 0, -9.81],
    "base": "base", "end_effector": "arm",
    "links": {
        "base": {},
        "arm": {"mass": 3.0, "com": [-0.25, 0, 0], "inertia": {"xx": 0.002, "yy": 0.03, "zz": 0.03}},
        "rotor": {"mass": 0.4, "com": [0, 0, 0], "inertia": {"axial": 1.0e-4, "transverse": 2.0e-4}},
    },
    "joints": {
        "swing": {"parent": "base", "child": "arm", "dh": {"a": 0.5, "alpha": 0, "d": 0, "theta": 0}},
        "motor": {"parent": "base", "child": "rotor", "dh": {"a": 0, "alpha": 0, "d": 0.05, "theta": 0}},
    },
    "actuators": {"M": {"joint": "motor"}},
    "reducers": {"red": {"input": "rotor", "output": "arm", "housing": "base",
                         "ratio": N_RATIO, "kind": "strain_wave"}},
}


def arm(eta: float | None):
    raw = copy.deepcopy(ARM1)
    raw["gravity"] = [0, -9.81, 0]          # the swing axis is z0: gravity in its plane
    if eta is not None:
        raw["reducers"]["red"]["efficiency"] = eta
    return compile_mechanism(parse_spec(raw, None, "reducer-1dof.yaml"))


def test_schema_and_model():
    m = arm(0.8)
    assert m.has_friction and m.friction.has_reducer_loss
    assert m.friction.reducer_efficiency.tolist() == [0.8]
    one = arm(1.0)
    assert one.friction is not None and not one.has_friction
    assert not one.friction.has_reducer_loss
    assert arm(None).friction is None
    for bad in (0.0, 1.2, -0.1):
        with pytest.raises(Exception):
            arm(bad)


@pytest.mark.parametrize("eta", [0.8, 0.65])
def test_lifting_and_lowering_closed_form(eta):
    """Constant speed: no inertia torque about the fixed axis, the motor holds gravity
    through the reducer: lifting (motor power > 0) xi = xi_0 / eta, lowering xi_0 eta,
    xi_0 = the frictionless torque (-gravity torque / N); the loss is >= 0 and equals
    P_in - dE/dt in both methods."""
    mech, plain = arm(eta), arm(None)
    q = np.radians(np.linspace(-80, 80, 81))[:, None]
    m_arm = 3.0                            # com 0.25 m from the joint (a - 0.25)
    for qd in (0.7, -0.7):
        args = (q, np.full_like(q, qd), np.zeros_like(q))
        ref = inverse_dynamics(plain, *args, engine="numpy")
        xi0 = ref.motor_torque.array[:, 0]
        # closed form of the frictionless torque: gravity moment of the arm / N
        np.testing.assert_allclose(np.abs(xi0), m_arm * 9.81 * 0.25 * np.abs(np.cos(q[:, 0]))
                                   / abs(N_RATIO), rtol=1e-10, atol=1e-12)
        for method in ("two_step", "simultaneous"):
            kw = {"engine": "numpy"} if method == "two_step" else {"method": "simultaneous"}
            r = inverse_dynamics(mech, *args, **kw)
            xi = r.motor_torque.array[:, 0]
            p = xi * r.motor_speed.array[:, 0]
            lift = p > 0
            assert lift.all() if qd > 0 else not lift.any()   # rising / falling com
            np.testing.assert_allclose(xi[lift], xi0[lift] / eta, rtol=1e-12)
            np.testing.assert_allclose(xi[~lift], xi0[~lift] * eta, rtol=1e-12)
            loss = r.friction.reducer_loss[:, 0]
            assert np.all(loss >= -1e-15 * np.abs(p).max())
            # loss = P_in - dE/dt: the power residual with the loss stays ~0
            assert np.abs(r.power_residual).max() <= 1e-10 * np.abs(p).max()
            np.testing.assert_allclose(r.friction.power_loss, loss, rtol=0, atol=1e-15)
            # the loss is (1 - eta) of the power the driving side gives
            p_drive = np.where(lift, np.abs(p), np.abs(xi0 * r.motor_speed.array[:, 0]))
            np.testing.assert_allclose(loss, (1 - eta) * p_drive, rtol=1e-10, atol=1e-14)


def test_output_torque_unchanged_and_input_torque():
    """The output torque (what reducer sizing reads) is the load's, the input torque in
    the table carries the loss: -tau/(N eta) lifting, -eta tau/N lowering."""
    from grmtool.dynamics.reducers import reducer_table
    eta = 0.75
    mech = arm(eta)
    q = np.radians(np.linspace(-60, 60, 31))[:, None]
    for qd in (0.7, -0.7):
        r = inverse_dynamics(mech, q, np.full_like(q, qd), np.zeros_like(q), engine="numpy")
        tau = r.reducer_torque.array
        tab = reducer_table(mech, tau, r.joint_rate, r.friction.reducer_couple)
        assert np.all(tab["loss"] >= 0)
        # the motor balances the reducer's torque on its (constant-speed) rotor
        np.testing.assert_allclose(tab["input_torque"][:, 0], -r.motor_torque.array[:, 0],
                                   rtol=1e-12, atol=1e-15)
        p_out = tau[:, 0] * tab["output_speed"][:, 0]
        drive = p_out > 0
        np.testing.assert_allclose(tab["input_torque"][drive, 0], -tau[drive, 0] / (N_RATIO * eta),
                                   rtol=1e-12)
        np.testing.assert_allclose(tab["input_torque"][~drive, 0], -eta * tau[~drive, 0] / N_RATIO,
                                   rtol=1e-12)


def sized(eta, friction: bool):
    path = ROOT / "mechanisms" / "reducer-arm-sized.yaml"
    spec, lines = load_spec(path)
    if friction:
        spec = with_friction(spec)
    data = spec.model_dump(exclude={"units"})
    for k, red in data["reducers"].items():
        red["efficiency"] = eta[k] if isinstance(eta, dict) else eta
    from grmtool.schema import MechanismSpec
    return compile_mechanism(MechanismSpec.model_validate(data), lines, str(path))


def _motion(mech, N=80, seed=3):
    rng = np.random.default_rng(seed)
    n = mech.n_primary
    return rng.normal(size=(N, n)), rng.normal(size=(N, n)), rng.normal(size=(N, n))


@pytest.mark.parametrize("friction", [False, True])
def test_two_step_equals_simultaneous_on_the_sized_arm(friction):
    eta = {"waist_rv": 0.8, "shoulder_hd": 0.7, "elbow_hd": 0.75}
    mech = sized(eta, friction)
    assert mech.friction.has_reducer_loss
    th = _motion(mech)
    a = inverse_dynamics(mech, *th, engine="numpy")
    b = inverse_dynamics(mech, *th, method="simultaneous")
    for x, y in ((a.motor_torque.array, b.motor_torque.array),
                 (a.reducer_torque.array, b.reducer_torque.array),
                 (a.tangential.array, b.tangential.array),
                 (a.friction.reducer_loss, b.friction.reducer_loss),
                 (a.friction.power_loss, b.friction.power_loss)):
        assert np.abs(x - y).max() <= 1e-9 * np.abs(y).max()
    for jf_a, jf_b in zip(a.bearing.values(), b.bearing.values()):
        for key in ("fx", "fy", "fz", "mx", "my"):
            assert np.abs(jf_a[key] - jf_b[key]).max() <= 1e-9 * max(np.abs(jf_b[key]).max(), 1e-300)
    p_in = np.abs(a.motor_power.array).sum(axis=1).max()
    assert np.all(a.friction.reducer_loss >= -1e-12 * p_in)
    assert np.abs(a.power_residual).max() <= 1e-9 * p_in
    # the lossy reducers change the motor torques noticeably
    plain = inverse_dynamics(mech.without_friction(), *th, engine="numpy")
    assert np.abs(a.motor_torque.array - plain.motor_torque.array).max() > 1e-3 * np.abs(
        plain.motor_torque.array).max()


def test_unit_efficiency_is_frictionless():
    mech = sized(1.0, False)
    assert not mech.has_friction
    plain = compile_mechanism(*load_spec(ROOT / "mechanisms" / "reducer-arm-sized.yaml"))
    th = _motion(mech)
    a = inverse_dynamics(mech, *th, engine="numpy")
    b = inverse_dynamics(plain, *th, engine="numpy")
    assert np.array_equal(a.motor_torque.array, b.motor_torque.array)
    # the fixed point run with eta = 1 and every other coefficient zero: 1e-15
    from grmtool.dynamics.kinematics import inertia_wrenches, link_motion
    from grmtool.dynamics.two_step import (applied_wrench_about_origin, two_step,
                                           two_step_with_friction)
    from dataclasses import replace
    m1 = replace(mech, friction=replace(mech.friction, reducer_efficiency=np.ones(3)))
    mo = link_motion(m1, *th)
    fs, ns = inertia_wrenches(m1, mo)
    f0, m0 = applied_wrench_about_origin(m1, mo, fs, ns)
    t, xi, jf, jm, _, fr, tau = two_step_with_friction(m1, mo, f0, m0)
    ref = two_step(plain, mo, fs, ns)
    for got, want in ((xi, ref.motor_torque), (tau, ref.reducer_torque), (jf, ref.joint_force),
                      (jm, ref.joint_moment)):
        assert np.abs(got - want).max() <= 1e-15 * max(np.abs(want).max(), 1.0)


def test_compiled_engines_leave_a_reducer_efficiency_to_numpy():
    """The compiled kernels have no reducer loss couple yet: "auto" runs such a mechanism
    on the numpy reference (a sweep's variants too), and an explicit compiled engine is
    refused with one line, instead of silently leaving the loss out."""
    from grmtool.analysis.engine import kernels_model, pick_engine
    from grmtool.errors import GrmError
    from grmtool.sweep.engine import variant_engine
    lossy, lossless = sized(0.8, False), sized(1.0, False)
    assert not kernels_model(lossy) and kernels_model(lossless)
    assert pick_engine(lossy, 10_000_000) == "numpy"
    assert variant_engine("auto", lossy) == "numpy"
    for engine in ("generated", "compiled"):
        with pytest.raises(GrmError, match="no reducer efficiency yet"):
            pick_engine(lossy, 1000, engine=engine)
