"""Random mechanisms that may contain reducers (``strategies.mechanisms(reducers=True)``):
the reducer drive mixed with direct drives, spur/internal/bevel trains and differentials,
with the housing on either side of the driven joint.

Properties: the file loads; the structure matrix and G equal the oracle's (Pinocchio's
angular Jacobians for the reducer condition (w_in - w_h).u_in = N (w_out - w_h).u_out,
the mesh velocity condition for the gears); two-step (numpy) equals the simultaneous
method (1e-9 of each column's peak, the reducers' output torques included); power
balance; motor torques from the spanning tree, A^{-1} G^T tau_tree; statics through A.
Tolerances as in test_random_mechanisms.py.
"""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from hypothesis import assume, given, strategies as st

import grmtool
from grmtool.dynamics.fast import HAVE_NUMBA

from .conftest import budget
from .oracle import build_tree, static_torques, tree_kinematics, tree_motor_torques
from .strategies import STATS, mechanisms, motions
from .test_random_mechanisms import (REL, _extra_load, differences, load, margin, outputs,  # noqa: F401
                                     workdir)


def _record(test: str, case) -> None:
    STATS[f"examples:{test}"] += 1
    if "reducers" in case.raw:
        STATS["with reducers"] += 1


def _with_reducer(case) -> None:
    assume("reducers" in case.raw)


def _all_outputs(res) -> dict:
    out = outputs(res)
    out["reducer_torque"] = res.reducer_torque.array
    return out


@budget(30)
@given(case=mechanisms(max_n=4, reducers=True), data=st.data())
def test_reducers_two_step_equals_simultaneous_and_power(case, data, workdir):
    _with_reducer(case)
    _record("reducers_two_step_vs_simultaneous", case)
    mech = load(case, workdir)
    assert mech.reducers.count == len(case.raw["reducers"])
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    run = lambda method: grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd,
                                                  load_force=lf, load_moment=lm, method=method)
    ref, sim = run("two-step"), run("simultaneous")
    assert sim.inconsistent is None or not np.any(sim.inconsistent)
    diff = differences(_all_outputs(ref), _all_outputs(sim), REL, "reducers: two-step vs"
                       " simultaneous", case)
    assert not diff, diff
    P = np.abs(ref.motor_power.array)
    rate = np.abs(ref.motor_speed.array).max(initial=0.0) + np.abs(theta_d).max()
    bound = 1e-9 * P.max(initial=0.0) + 1e-13 * (1.0 + ref.kinetic_energy.max() * rate + P.max(initial=0.0))
    worst = float(np.abs(ref.power_residual).max())
    margin("reducers: power balance", worst / bound)
    assert worst <= bound, yaml.safe_dump(case.raw, sort_keys=False)


@budget(25)
@given(case=mechanisms(max_n=4, reducers=True), data=st.data())
def test_reducers_against_the_spanning_tree(case, data, workdir):
    """G and A from the oracle's velocity conditions equal grmtool's; xi = A^{-1} G^T
    tau_tree (Pinocchio rnea) to 1e-9 of each actuator's peak; at rest A xi = dV/dtheta - W."""
    _with_reducer(case)
    _record("reducers_tree", case)
    mech = load(case, workdir)
    tree = build_tree(case.raw)
    names, G, A, resid = tree_kinematics(tree)
    assert resid < 1e-9
    order = [mech.joint_names.index(j) for j in names]
    np.testing.assert_allclose(mech.G[order], G, rtol=0, atol=1e-9 * max(1.0, np.abs(G).max()))
    np.testing.assert_allclose(mech.A, A, rtol=0, atol=1e-9 * max(1.0, np.abs(A).max()))
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    want = tree_motor_torques(tree, names, G, A, theta, theta_d, theta_dd)
    got = res.motor_torque.array
    tol = np.maximum(1e-9 * np.abs(want).max(axis=0), 1e-15 * max(np.abs(want).max(), 1e-300))
    r = float((np.abs(got - want).max(axis=0) / tol).max())
    margin("reducers: tree motor torques", r)
    assert r <= 1.0, yaml.safe_dump(case.raw, sort_keys=False)
    zero = np.zeros_like(theta[:2])
    rest = grmtool.inverse_dynamics(mech, theta[:2], zero, zero)
    for s in range(2):
        tau, E = static_torques(tree, names, G, theta[s])
        E = max(E, 1e-9)
        err = np.abs(A @ rest.motor_torque.array[s] - tau).max()
        margin("reducers: statics", err / (1e-8 * E))
        assert err <= 1e-8 * E, yaml.safe_dump(case.raw, sort_keys=False)


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@budget(2)                                  # each example compiles two kernels (~10 s)
@given(case=mechanisms(max_n=3, reducers=True), data=st.data())
def test_reducers_compiled_kernels_equal_numpy(case, data, workdir):
    """Both compiled kernels (generated: constants as literals; topology: constants as an
    argument) against the numpy reference with reducers, every output and the reducers'
    output torques, 1e-12 of each group's peak (at least 1)."""
    _with_reducer(case)
    _record("reducers_compiled_vs_numpy", case)
    mech = load(case, workdir)
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))
    run = lambda engine: grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd,
                                                  load_force=lf, load_moment=lm, engine=engine)
    ref = run("numpy")
    want = _all_outputs(ref)
    want.update(power_residual=ref.power_residual, axial_residual=ref.axial_residual)
    for engine in ("generated", "compiled"):
        res = run(engine)
        got = _all_outputs(res)
        got.update(power_residual=res.power_residual, axial_residual=res.axial_residual)
        for key, y in want.items():
            scale = max(float(np.abs(y).max(initial=0.0)), 1.0)
            err = float(np.abs(got[key] - y).max(initial=0.0))
            margin(f"reducers: {engine} vs numpy", err / (1e-12 * scale))
            assert err <= 1e-12 * scale, (engine, key, err / scale,
                                          yaml.safe_dump(case.raw, sort_keys=False))
