"""Random valid mechanisms (spur, internal and bevel trains, idlers, differentials, gears on
moving carriers) rewritten with origin/axis joints by ``dh_to_origin_axis`` give the same
results as written with D-H (docs/formats.md, "Joint frames")."""
from __future__ import annotations

import numpy as np
from hypothesis import assume, given, strategies as st

import grmtool
from grmtool.interop.convert import dh_to_origin_axis
from grmtool.model.compile import compile_mechanism
from grmtool.analysis.results import output_arrays
from grmtool.schema import parse_spec

from .conftest import budget
from .strategies import mechanisms, motions


@budget(25)
@given(case=mechanisms(), data=st.data())
def test_origin_axis_rewrite_gives_same_results(case, data):
    try:
        m_dh = compile_mechanism(parse_spec(case.raw))
    except grmtool.MechanismError as exc:
        assume("structure matrix is singular" not in str(exc))
        raise
    m_ax = compile_mechanism(parse_spec(dh_to_origin_axis(case.raw)))
    theta, theta_d, theta_dd = data.draw(motions(m_dh.n_primary), label="motion")
    r_dh = grmtool.inverse_dynamics(m_dh, theta, theta_d, theta_dd, engine="numpy")
    r_ax = grmtool.inverse_dynamics(m_ax, theta, theta_d, theta_dd, engine="numpy")
    for key, x in output_arrays(r_ax).items():
        y = output_arrays(r_dh)[key]
        if y.size == 0:
            continue
        peak = max(float(np.abs(y).max()), 1e-9)
        err = float(np.abs(x - y).max())
        assert err <= 1e-10 * peak, f"{key}: {err:.3e} of peak {peak:.3e}"
