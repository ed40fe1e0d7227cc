"""grmtool.dynamics.simulate against oracles that share none of its integration code path:

- analyze(simulate(τ)) returns τ (the two-step inverse dynamics on the written motion);
- no gravity, no load, no torque: the kinetic energy (Pinocchio's, on the spanning tree)
  is conserved to the integrator's tolerance;
- a gearless arm: the motion equals Pinocchio's aba integrated the same way;
- tracking: follows the reference without limits; with limits, never exceeds them.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator

import grmtool
from grmtool.dynamics.simulate import SPEED_BAND, simulate_torques, simulate_tracking
from grmtool.trajectory import quintic

from .pin_tree import MECH_DIR, build_tree, write_yaml
from .test_pinocchio import _random_arm

PAPER = MECH_DIR / "paper-3dof.yaml"


def _move(mech, duration=0.2, rate=100.0, scale=1.0):
    n = mech.n_primary
    end = scale * np.linspace(0.6, -0.5, n)
    return quintic(duration, np.zeros(n), end, rate_hz=rate)


@pytest.mark.parametrize("name", ["paper-3dof", "bendix-wrist"])
def test_analyze_of_simulate_returns_the_torques(name):
    mech = grmtool.load_mechanism(MECH_DIR / f"{name}.yaml")
    ref = _move(mech)
    xi = grmtool.analyze(mech, ref).motor_torque.array
    rng = np.random.default_rng(1)
    xi = xi * (1.0 + 0.2 * rng.normal(size=xi.shape[1]))       # not the reference's torques
    sim = simulate_torques(mech, ref.t, xi, ref.theta[0], ref.theta_d[0])
    assert np.abs(sim.trajectory.theta - ref.theta).max() > 1e-4   # it moved differently
    back = grmtool.analyze(mech, sim.trajectory).motor_torque.array
    err = np.abs(back - xi).max()
    assert err <= 1e-8 * np.abs(xi).max(), f"|analyze(simulate(τ)) - τ| = {err:.3e}"


def test_energy_is_conserved_without_gravity_and_torque(tmp_path):
    raw = build_tree(PAPER).raw
    raw = dict(raw, gravity=[0.0, 0.0, 0.0])
    raw.pop("load", None)
    path = write_yaml(tmp_path / "free.yaml", raw)
    mech = grmtool.load_mechanism(path)
    tree = build_tree(raw)
    n = mech.n_primary
    t = np.linspace(0.0, 0.3, 31)
    rtol = 1e-10
    sim = simulate_torques(mech, t, np.zeros((t.size, mech.n_actuators)), np.zeros(n),
                           np.array([3.0, -2.0, 4.0]), rtol=rtol, atol=1e-12)
    tr = sim.trajectory
    q, v = tr.theta @ mech.G.T, tr.theta_d @ mech.G.T
    T = np.array([tree.kinetic_energy(mech.joint_names, q[s], v[s]) for s in range(t.size)])
    assert np.abs(tr.theta[-1] - tr.theta[0]).max() > 0.3               # it moved
    drift = np.abs(T - T[0]).max() / T[0]
    assert drift <= 100 * rtol, f"kinetic energy drifts by {drift:.3e} (rtol {rtol:g})"


def test_gearless_arm_equals_pinocchio_aba(tmp_path):
    rng = np.random.default_rng(42)
    raw = _random_arm(rng, 3, "rad")
    mech = grmtool.load_mechanism(write_yaml(tmp_path / "arm.yaml", raw))
    assert mech.gears.count == 0
    tree = build_tree(raw)
    names = tree.primary_joints
    n = mech.n_primary
    t = np.linspace(0.0, 0.25, 26)
    xi = rng.normal(0.0, 5.0, (t.size, mech.n_actuators))
    theta0, theta_d0 = rng.uniform(-1, 1, n), rng.normal(0, 1, n)
    opts = dict(method="RK45", rtol=1e-10, atol=1e-12)
    sim = simulate_torques(mech, t, xi, theta0, theta_d0, **opts)
    # the oracle: joint torques from the raw actuator table, Pinocchio aba, same integrator
    col = {a: names.index(spec["joint"]) for a, spec in raw["actuators"].items()}
    tau = np.zeros((t.size, n))
    for a, name in enumerate(mech.actuator_names):
        tau[:, col[name]] = xi[:, a]
    tau_at = PchipInterpolator(t, tau, axis=0)
    fext = tree.load_fext()

    def rhs(tt, x):
        q, v = tree.to_pin(names, x[:n]), tree.to_pin(names, x[n:])
        acc = pin.aba(tree.model, tree.data, q, v, tree.to_pin(names, tau_at(tt)), fext)
        return np.concatenate([x[n:], tree.from_pin(names, acc)])

    sol = solve_ivp(rhs, (t[0], t[-1]), np.concatenate([theta0, theta_d0]), t_eval=t, **opts)
    assert sol.status == 0
    np.testing.assert_allclose(sim.trajectory.theta, sol.y[:n].T, rtol=0, atol=1e-7)
    np.testing.assert_allclose(sim.trajectory.theta_d, sol.y[n:].T, rtol=0, atol=1e-6)


def test_tracking_without_limits_follows_the_reference():
    mech = grmtool.load_mechanism(PAPER)
    ref = _move(mech)
    sim = simulate_tracking(mech, ref, kp=400.0, kd=40.0, limits=False)
    assert np.abs(sim.error).max() < 1e-5
    assert not sim.torque_limited.any() and not sim.speed_limited.any()
    back = grmtool.analyze(mech, sim.trajectory).motor_torque.array
    np.testing.assert_allclose(back, sim.motor_torque, rtol=0,
                               atol=1e-8 * np.abs(sim.motor_torque).max())


def test_tracking_respects_torque_and_speed_limits(tmp_path):
    mech0 = grmtool.load_mechanism(PAPER)
    ref = _move(mech0, duration=0.3, rate=100.0, scale=2.0)
    free = simulate_tracking(mech0, ref, limits=False)
    peak_free = np.abs(free.motor_torque).max(axis=0)
    speed_free = np.abs(free.trajectory.theta_d @ mech0.A).max(axis=0)
    raw = build_tree(PAPER).raw
    acts = {}
    for a, name in enumerate(mech0.actuator_names):
        acts[name] = dict(raw["actuators"][name], peak_torque=float(0.5 * peak_free[a]),
                          max_speed=float(0.7 * speed_free[a]))
    raw = dict(raw, actuators=acts)
    mech = grmtool.load_mechanism(write_yaml(tmp_path / "limited.yaml", raw))
    sim = simulate_tracking(mech, ref)
    peak = np.array([acts[a]["peak_torque"] for a in mech.actuator_names])
    vmax = np.array([acts[a]["max_speed"] for a in mech.actuator_names])
    assert (np.abs(sim.motor_torque) <= peak * (1 + 1e-12)).all()
    assert sim.torque_limited.any(axis=0).all()                    # every motor saturated
    speed = np.abs(sim.trajectory.theta_d @ mech.A)
    assert (speed <= vmax * (1 + 1e-3)).all(), (speed.max(axis=0), vmax)
    assert sim.speed_limited.any()
    assert np.abs(sim.error).max() > 1e-3                          # it could not keep up
    assert 0 < SPEED_BAND < 1


def test_progress_is_reported_and_ends_at_one():
    mech = grmtool.load_mechanism(PAPER)
    ref = _move(mech, duration=0.1, rate=50.0)
    seen = []
    sim = simulate_torques(mech, ref.t, np.zeros((ref.t.size, mech.n_actuators)),
                           progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0.0 <= f <= 1.0 for f in seen)
    assert sim.info["function_evaluations"] > 0 and sim.info["method"] == "RK45"
