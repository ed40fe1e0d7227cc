"""Friction and efficiency (docs/theory.md section 10) against oracles that share no code
with the two-step friction fixed point: closed forms, the power balance, and the
simultaneous method (its own friction law, written in the world frame)."""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from grmtool.analysis import inverse_dynamics
from grmtool.dynamics import checks
from grmtool.dynamics.two_step import two_step_with_friction
from grmtool.dynamics.kinematics import inertia_wrenches, link_motion
from grmtool.dynamics.two_step import applied_wrench_about_origin, two_step
from grmtool.model.compile import compile_mechanism
from grmtool.model.friction import tooth_loss_factor, with_friction
from grmtool.schema import load_spec, parse_spec

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(p for p in (ROOT / "mechanisms").glob("*.yaml")
                 if not p.name.endswith("-sweep.yaml"))


def shipped(path: Path, **kw):
    spec, lines = load_spec(path)
    return compile_mechanism(with_friction(spec, **kw), lines, str(path))


def motion(mech, N=120, seed=0):
    rng = np.random.default_rng(seed)
    n = mech.n_primary
    return rng.normal(size=(N, n)), rng.normal(size=(N, n)), rng.normal(size=(N, n))


def spur(efficiency: float | None = None, **extra):
    """spur-1dof with only a mesh efficiency (or other friction keys in ``extra``)."""
    data = yaml.safe_load((ROOT / "mechanisms" / "spur-1dof.yaml").read_text())
    if efficiency is not None:
        data["gears"]["g_pa"]["efficiency"] = efficiency
    for k, v in extra.items():
        data[k] = v
    return compile_mechanism(parse_spec(data, None, "spur-1dof.yaml"))


# ---------------------------------------------------------------- zero coefficients
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_zero_coefficients_equal_frictionless(path):
    """Every coefficient zero: no friction (has_friction False), and the fixed point run
    anyway with the zero model gives today's results to 1e-15."""
    mech = shipped(path, mesh_mu=0.0, bearing_mu=0.0, bearing_drag=0.0, rotor_viscous=0.0,
                   rotor_coulomb=0.0)
    assert mech.friction is not None and not mech.has_friction
    plain = compile_mechanism(*load_spec(path), str(path))
    th = motion(mech)
    a = inverse_dynamics(mech, *th, engine="numpy")
    b = inverse_dynamics(plain, *th, engine="numpy")
    assert a.friction is None
    assert np.array_equal(a.motor_torque.array, b.motor_torque.array)
    mo = link_motion(mech, *th)
    fs, ns = inertia_wrenches(mech, mo)
    f0, m0 = applied_wrench_about_origin(mech, mo, fs, ns)
    t, xi, jf, jm, _, fr, _tau = two_step_with_friction(mech, mo, f0, m0)
    ref = two_step(plain, mo, fs, ns)
    for got, want in ((xi, ref.motor_torque), (t, ref.tangential), (jf, ref.joint_force),
                      (jm, ref.joint_moment)):
        assert np.abs(got - want).max() <= 1e-15 * max(np.abs(want).max(), 1.0)
    assert np.all(fr.power_loss == 0.0)


# ---------------------------------------------------------------- closed forms
MGL = 2.0 * 9.81 * 0.2        # spur-1dof: m g l of the arm; xi_0 = -0.2 m g l cos q at qdd = 0


@pytest.mark.parametrize("eta", [0.97, 0.9])
def test_spur_pair_lifting_and_lowering_closed_form(eta):
    """Constant speed: lifting, the motor gives load torque / (ratio eta); lowering
    (back-driven), load torque eta / ratio."""
    mech = spur(eta)
    q = np.radians(np.linspace(-70, 70, 41))[:, None]
    xi0 = -0.2 * MGL * np.cos(q[:, 0])              # frictionless, closed form
    for qd, factor in ((0.5, 1 / eta), (-0.5, eta)):
        r = inverse_dynamics(mech, q, np.full_like(q, qd), np.zeros_like(q), engine="numpy")
        xi = r.motor_torque.array[:, 0]
        motor_power = xi * r.motor_speed.array[:, 0]
        assert np.all(motor_power > 0) if qd > 0 else np.all(motor_power < 0)   # lift / lower
        np.testing.assert_allclose(xi, xi0 * factor, rtol=1e-12, atol=0)
        s = inverse_dynamics(mech, q, np.full_like(q, qd), np.zeros_like(q),
                             method="simultaneous")
        np.testing.assert_allclose(s.motor_torque.array[:, 0], xi0 * factor, rtol=1e-12)
        # the loss is (1 - eta) of the power the driving side gives
        p_in = np.abs(xi * r.motor_speed.array[:, 0]) if qd > 0 else \
            np.abs(MGL * np.cos(q[:, 0]) * qd)
        np.testing.assert_allclose(r.friction.mesh_loss[:, 0], (1 - eta) * p_in, rtol=1e-10)


def test_tooth_loss_factor_closed_form():
    """H_V of ISO/TR 14179-2 for z 20/40, 20 deg, standard teeth, by hand."""
    a = math.radians(20)
    def eps(z):
        return z / (2 * math.pi) * (math.tan(math.acos(z * math.cos(a) / (z + 2))) - math.tan(a))
    e1, e2 = eps(20), eps(40)
    want = math.pi * (2 + 1) / (20 * 2) * (1 - e1 - e2 + e1 ** 2 + e2 ** 2)
    assert tooth_loss_factor(20, 40, a) == pytest.approx(want, rel=1e-14)
    assert 1.5 < e1 + e2 < 1.8                     # a plausible contact ratio
    mech = spur(None)
    data = yaml.safe_load((ROOT / "mechanisms" / "spur-1dof.yaml").read_text())
    data["gears"]["g_pa"]["friction"] = {"mu": 0.06}
    m2 = compile_mechanism(parse_spec(data, None, "x.yaml"))
    assert m2.friction.mesh_efficiency[0] == pytest.approx(
        1 - 0.06 * tooth_loss_factor(18, 90, a), rel=1e-14)
    assert mech.friction is None


def test_power_flow_reversal_switches_loss_side():
    """Constant speed through q = 90 deg: the gravity torque and so t change sign, the
    power through the mesh reverses there, and the motor torque switches from
    xi_0 / eta (motor drives) to xi_0 eta (back-driven) at that sample."""
    eta = 0.95
    mech = spur(eta)
    q = np.radians(np.linspace(60, 120, 601))[:, None]
    r = inverse_dynamics(mech, q, np.full_like(q, 0.5), np.zeros_like(q), engine="numpy")
    xi = r.motor_torque.array[:, 0]
    xi0 = -0.2 * MGL * np.cos(q[:, 0])
    pitch = r.tangential.array[:, 0] * mech.gears.radius_j[0] * r.motor_speed.array[:, 0]
    drives = pitch < 0            # power into j (the pinion) at the pitch point < 0: j drives
    assert drives[:300].all() and not drives[301:].any()
    np.testing.assert_allclose(xi[drives], xi0[drives] / eta, rtol=1e-12)
    np.testing.assert_allclose(xi[~drives], xi0[~drives] * eta, rtol=1e-12, atol=1e-15)
    assert np.count_nonzero(np.diff(np.sign(xi[np.abs(xi) > 1e-12]))) == 1   # one sign change


def _reversal(mech):
    t = np.linspace(0, 2, 4001)
    q = 0.3 * np.sin(np.pi * t)[:, None]
    qd = 0.3 * np.pi * np.cos(np.pi * t)[:, None]
    qdd = -0.3 * np.pi ** 2 * np.sin(np.pi * t)[:, None]
    r = inverse_dynamics(mech, q, qd, qdd, engine="numpy")
    return r.motor_torque.array[:, 0], r.motor_speed.array[:, 0]


def test_near_zero_speed_is_smooth():
    """A motion reversing through zero speed: with tanh(omega/omega_s) the switch from
    xi_0/eta to xi_0 eta is spread over the samples where |omega| ~ omega_s, so no
    sample-to-sample step exceeds the frictionless step plus the switch size times the
    speed step over omega_s; with a vanishing omega_s the whole switch lands in one step
    (the bound is tight enough to fail)."""
    eta, scale = 0.9, 0.05
    xi, w = _reversal(spur(eta, friction_speed_scale=scale))
    xi0, _ = _reversal(spur(None))
    step0 = np.abs(np.diff(xi0)).max()
    switch = np.abs(xi0).max() * (1 / eta - eta)
    bound = step0 + switch * np.abs(np.diff(w)).max() / scale
    assert np.abs(np.diff(xi)).max() <= bound
    assert np.abs(np.diff(xi)).max() > 10 * step0          # the switch is there
    sharp, _ = _reversal(spur(eta, friction_speed_scale=1e-9))
    assert np.abs(np.diff(sharp)).max() > 0.5 * switch * np.abs(np.cos(0.3)) * 0.9


# ---------------------------------------------------------------- power and the oracle
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_loss_nonnegative_and_power_balance(path):
    mech = shipped(path)
    th = motion(mech, seed=3)
    r = inverse_dynamics(mech, *th, engine="numpy")
    fr = r.friction
    assert fr.mesh_loss.min() >= 0 and fr.bearing_loss.min() >= 0 and fr.rotor_loss.min() >= 0
    mo = link_motion(mech, *th)
    fs, ns = inertia_wrenches(mech, mo)
    p_in = r.motor_power.array.sum(axis=1) + checks.load_power(mech, mo)
    de = checks.energy_rate(mo, fs, ns)
    scale = np.abs(r.motor_power.array).max()
    assert np.abs(p_in - de - fr.power_loss).max() <= 1e-12 * scale
    assert np.abs(r.power_residual).max() <= 1e-12 * scale
    assert fr.power_loss.max() > 1e-4 * scale              # friction is really on
    assert fr.iterations < 40 and fr.change <= 1e-12


def _peak_rel(a, b):
    return np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
@pytest.mark.parametrize("coeffs", [{}, {"efficiency": 0.9, "bearing_mu": 0.004}],
                         ids=["typical", "lossy"])
def test_two_step_agrees_with_simultaneous(path, coeffs):
    mech = shipped(path, **coeffs)
    th = motion(mech, seed=5)
    a = inverse_dynamics(mech, *th, engine="numpy")
    b = inverse_dynamics(mech, *th, method="simultaneous")
    assert not b.inconsistent.any()
    for x, y in ((a.motor_torque.array, b.motor_torque.array),
                 (a.tangential.array, b.tangential.array), (a.radial.array, b.radial.array),
                 (a.axial.array, b.axial.array), (a.joint_force, b.joint_force),
                 (a.joint_moment, b.joint_moment),
                 (a.friction.mesh_loss, b.friction.mesh_loss),
                 (a.friction.bearing_torque, b.friction.bearing_torque),
                 (a.friction.power_loss, b.friction.power_loss)):
        if y.size:
            assert _peak_rel(x, y) <= 1e-9
    # the axial balance of every joint holds in the two-step method (the simultaneous
    # method solves it as one of its equations): nothing is left about any joint's axis
    assert np.abs(a.axial_residual).max() <= 1e-9 * np.abs(a.motor_torque.array).max()
    if mech.reducers.count:      # reducers with friction: their torques agree too
        assert _peak_rel(a.reducer_torque.array, b.reducer_torque.array) <= 1e-9
    # and friction changed the answer (the test can fail)
    c = inverse_dynamics(mech.without_friction(), *th, engine="numpy")
    assert _peak_rel(a.motor_torque.array, c.motor_torque.array) > 1e-4


def test_unreachable_efficiency_is_refused():
    from grmtool.errors import MechanismError
    data = yaml.safe_load((ROOT / "mechanisms" / "spur-1dof.yaml").read_text())
    data["gears"]["g_pa"]["friction"] = {"mu": 0.05}
    data["gears"]["g_pa"]["efficiency"] = 0.98
    with pytest.raises(MechanismError, match="either friction"):
        parse_spec(data, None, "x.yaml")


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_each_mesh_passes_eta_of_its_input(path):
    """Spur, internal and bevel pairs alike: where the power through a mesh is clearly
    one way (|sigma| = 1), the driven gear gets eta of what the driving gear gives: loss =
    (1 - eta) x input, from the simultaneous method's world-frame powers of the couple."""
    mech = shipped(path, bearing_mu=0.0, bearing_drag=0.0, rotor_viscous=0.0, rotor_coulomb=0.0,
                   speed_scale=1e-6)
    th = motion(mech, seed=11)
    s = inverse_dynamics(mech, *th, method="simultaneous")
    eta = mech.friction.mesh_efficiency
    fr = s.friction
    clear = fr.mesh_input > 1e-6 * fr.mesh_input.max()
    assert clear.sum() > 0.5 * clear.size
    np.testing.assert_allclose(fr.mesh_loss[clear], ((1 - eta) * fr.mesh_input)[clear],
                               rtol=1e-9)
    kinds = set(mech.gears.kind)
    assert kinds <= {"external", "internal", "bevel"}



@pytest.mark.parametrize("stem", ["bendix-wrist", "paper-3dof", "ur5-bevel-wrist"])
def test_reference_iterates_past_the_warning_tolerance(stem):
    """The numpy reference, the yardstick of the compiled kernels, goes on to a change of
    REFERENCE_TOLERANCE, not only to the warning's TOLERANCE (stopped at 1e-12, a slowly
    contracting random mechanism was 6.2e-12 of its peak mesh couple from the kernels)."""
    import warnings
    from grmtool.dynamics.friction import REFERENCE_TOLERANCE, TOLERANCE
    assert REFERENCE_TOLERANCE <= TOLERANCE / 100
    mech = shipped(ROOT / "mechanisms" / f"{stem}.yaml")
    th, thd, thdd = motion(mech, N=200, seed=4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # converged: no warning
        r = inverse_dynamics(mech, th, thd, thdd, engine="numpy")
    assert float(np.max(r.friction.change)) <= REFERENCE_TOLERANCE
