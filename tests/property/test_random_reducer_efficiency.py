"""Reducer efficiency on random mechanisms with reducers (``strategies.mechanisms(
reducers=True)``), each reducer with an efficiency in [0.6, 1] and now and then the other
friction terms: the two-step fixed point against the simultaneous method's own reducer
loss law (1e-9 of each column's peak, the reducers' output torques and losses included),
every loss >= 0, the power balance P_in - dE/dt - P_loss = 0."""
from __future__ import annotations

import copy
import warnings

import numpy as np
from hypothesis import assume, given, strategies as st

import grmtool

from .conftest import budget
from .strategies import STATS, mechanisms, motions
from .test_random_mechanisms import (FLOOR, REL, _extra_load, differences, load, outputs,  # noqa: F401
                                     workdir)


@budget(20)
@given(case=mechanisms(max_n=4, reducers=True), data=st.data())
def test_reducer_efficiency_two_step_equals_simultaneous(case, data, workdir):
    assume("reducers" in case.raw)
    raw = copy.deepcopy(case.raw)
    for red in raw["reducers"].values():
        red["efficiency"] = data.draw(st.floats(0.6, 1.0), label="efficiency")
    if data.draw(st.booleans(), label="other friction"):
        for g in (raw.get("gears") or {}).values():
            g["efficiency"] = data.draw(st.floats(0.9, 1.0), label="mesh efficiency")
        for a in raw["actuators"].values():
            a["friction"] = {"viscous": 1e-3, "coulomb": 0.05}
    raw["friction_speed_scale"] = data.draw(st.sampled_from([1e-3, 1e-2, 0.1]), label="omega_s")
    case = type(case)(raw=raw, info=case.info)
    mech = load(case, workdir)
    STATS["examples:reducer_efficiency_two_step_vs_simultaneous"] += 1
    theta, theta_d, theta_dd = data.draw(motions(mech.n_primary), label="motion")
    lf, lm = _extra_load(data, len(theta))

    def run(**kw):
        return grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd, load_force=lf,
                                        load_moment=lm, **kw)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ref = run(method="two-step", engine="numpy")
        sim = run(method="simultaneous")
    assert not [w for w in caught if "did not converge" in str(w.message)]
    assert sim.inconsistent is None or not np.any(sim.inconsistent)
    a, b = outputs(ref), outputs(sim)
    a["reducer_torque"], b["reducer_torque"] = ref.reducer_torque.array, sim.reducer_torque.array
    if mech.has_friction:
        a["reducer_loss"], b["reducer_loss"] = ref.friction.reducer_loss, sim.friction.reducer_loss
    diff = differences(a, b, REL, "reducer efficiency: two-step vs simultaneous", case)
    assert not diff, diff
    if mech.has_friction:
        fr = ref.friction
        assert fr.change <= 1e-12
        scale = max(np.abs(ref.motor_power.array).max(initial=0), FLOOR)
        if fr.reducer_loss is not None:
            assert fr.reducer_loss.min() >= -1e-12 * scale
        assert np.abs(ref.power_residual).max() <= 1e-9 * scale
        peak = max(np.abs(sim.friction.power_loss).max(), FLOOR)
        assert np.abs(fr.power_loss - sim.friction.power_loss).max() <= REL * peak
