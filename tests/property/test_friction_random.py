"""Friction on random valid mechanisms (``strategies.frictional_mechanisms``): the
two-step fixed point against the simultaneous method's own friction law, every output,
1e-9 of each column's peak; the power balance P_in - dE/dt - P_loss = 0 with every loss
>= 0."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import assume, event, given, strategies as st

import grmtool
from grmtool.dynamics.fast import HAVE_NUMBA

from .conftest import budget
from .strategies import STATS, frictional_mechanisms, motions
from .test_random_mechanisms import (FLOOR, REL, _extra_load, differences, mismatch, outputs,
                                     workdir, write)  # noqa: F401 (workdir: a fixture)


def _load(case, workdir):
    try:
        return grmtool.load_mechanism(write(case.raw, workdir / "friction.yaml"))
    except grmtool.MechanismError as exc:
        if "structure matrix is singular" in str(exc):
            assume(False)           # the frictionless suite checks these refusals
        if "cannot be reached by friction" in str(exc):
            STATS["friction:rejected (unreachable efficiency)"] += 1
            event("rejected: unreachable mesh efficiency")
            assume(False)
        raise


def both_methods(mech, data):
    """A drawn motion and end-effector load through the numpy two-step method and the
    simultaneous method: (two-step, simultaneous, the "did not converge" warnings)."""
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))

    def run(**kw):
        return grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                        load_moment=lm, **kw)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ref = run(method="two-step", engine="numpy")
        sim = run(method="simultaneous")
    return ref, sim, [str(w.message) for w in caught if "did not converge" in str(w.message)]


def check_losses(ref, sim) -> None:
    """The two-step fixed point converged, every loss >= 0, the power balance
    P_in - dE/dt - P_loss = 0 and the two methods' total loss power agree."""
    fr = ref.friction
    assert fr.change <= 1e-12
    for loss in (fr.mesh_loss, fr.bearing_loss, fr.rotor_loss):
        assert loss.size == 0 or loss.min() >= 0
    scale = max(np.abs(ref.motor_power.array).max(initial=0), FLOOR)
    if fr.reducer_loss is not None:
        assert fr.reducer_loss.min() >= -1e-12 * scale
    assert np.abs(ref.power_residual).max() <= 1e-9 * scale
    # the total loss power by the rule of every other column (REL of its peak, at least
    # FLOOR): it had a floor of REL * FLOOR = 1e-18 W, below the round-off of a
    # near-static example where both methods give zero (1.2e-17 W in one CI run)
    ratio, _ = mismatch(fr.power_loss, sim.friction.power_loss, REL)
    assert ratio <= 1.0, ratio


@budget(15)
@given(case=frictional_mechanisms(), data=st.data())
def test_friction_two_step_equals_simultaneous(case, data, workdir):
    mech = _load(case, workdir)
    STATS["examples:friction_two_step_vs_simultaneous"] += 1
    ref, sim, locked = both_methods(mech, data)
    if locked:
        # a self-locking case (no fixed point: bearing friction grows faster than the
        # load it causes): both methods must say so, and the case is counted, not compared
        assert len(locked) == 2, locked
        STATS["friction:no fixed point (self-locking), both methods warn"] += 1
        event("friction: no fixed point")
        assume(False)
    assert sim.inconsistent is None or not np.any(sim.inconsistent)
    diff = differences(outputs(ref), outputs(sim), REL, "friction: two-step vs simultaneous",
                       case)
    assert not diff, diff
    if mech.has_friction:
        check_losses(ref, sim)


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@budget(1)                                  # each example compiles two kernels (5-30 s)
@given(case=frictional_mechanisms(max_n=2), data=st.data())
def test_friction_compiled_kernels_equal_numpy(case, data, workdir):
    """Both compiled kernels (the fixed point per sample, dynamics/emit_friction.py)
    against the numpy reference's fixed point: every output and every friction term,
    1e-12 of each group's peak (floor 1e-12 of the motor power's for the losses).
    Up to 2 primary joints here (every drive mode, gear kind and friction law is still
    drawn); the exhaustive run draws more and larger mechanisms (below)."""
    _compiled_equal_numpy(case, data, workdir)


@pytest.mark.exhaustive
@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@budget(3)                                  # a 6-joint friction kernel: up to a minute
@given(case=frictional_mechanisms(), data=st.data())
def test_friction_compiled_kernels_equal_numpy_exhaustive(case, data, workdir):
    _compiled_equal_numpy(case, data, workdir)


def _compiled_equal_numpy(case, data, workdir):
    mech = _load(case, workdir)
    assume(mech.has_friction)
    STATS["examples:friction_compiled_vs_numpy"] += 1
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))

    def run(engine):
        return grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                        load_moment=lm, engine=engine)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ref = run("numpy")
        gen, topo = run("generated"), run("compiled")
    locked = [str(w.message) for w in caught if "did not converge" in str(w.message)]
    if locked:              # self-locking: every engine says so
        assert len(locked) == 3, locked
        assume(False)
    want = outputs(ref)
    fr = ref.friction
    power = max(float(np.abs(ref.motor_power.array).max(initial=0)), 1.0)
    for res in (gen, topo):
        got = outputs(res)
        for key, y in want.items():
            scale = max(float(np.abs(y).max(initial=0)), 1.0)
            assert np.abs(got[key] - y).max(initial=0) <= 1e-12 * scale, key
        for key in ("mesh_couple", "mesh_loss", "mesh_input", "bearing_torque", "bearing_loss",
                    "rotor_torque", "rotor_loss"):
            y = getattr(fr, key)
            floor = 1e-12 * (power if "loss" in key or "input" in key else 1.0)
            scale = max(float(np.abs(y).max(initial=0)) * 1e-12, floor)
            assert np.abs(getattr(res.friction, key) - y).max(initial=0) <= scale, key
        assert res.friction.change <= 1e-12
