"""Reducer efficiency on random mechanisms with reducers (``strategies.mechanisms(
reducers=True)``), each reducer with an efficiency in [0.6, 1] and now and then the other
friction terms: the two-step fixed point against the simultaneous method's own reducer
loss law (1e-9 of each column's peak, the reducers' output torques and losses included),
every loss >= 0, the power balance P_in - dE/dt - P_loss = 0."""
from __future__ import annotations

import copy

import numpy as np
from hypothesis import assume, given, strategies as st

from .conftest import budget
from .strategies import STATS, mechanisms
from .test_friction_random import both_methods, check_losses
from .test_random_mechanisms import REL, differences, load, outputs, workdir  # noqa: F401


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
    ref, sim, locked = both_methods(mech, data)
    assert not locked
    assert sim.inconsistent is None or not np.any(sim.inconsistent)
    a, b = outputs(ref), outputs(sim)
    a["reducer_torque"], b["reducer_torque"] = ref.reducer_torque.array, sim.reducer_torque.array
    if mech.has_friction:
        a["reducer_loss"], b["reducer_loss"] = ref.friction.reducer_loss, sim.friction.reducer_loss
    diff = differences(a, b, REL, "reducer efficiency: two-step vs simultaneous", case)
    assert not diff, diff
    if mech.has_friction:
        check_losses(ref, sim)
