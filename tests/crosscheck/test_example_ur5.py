"""The worked example mechanisms/ur5-bevel-wrist.yaml (an imported UR5 with a bevel-gear
wrist drive, docs/example-ur5-wrist.md). It is a shipped mechanism, so the checks that loop
over mechanisms/ (Pinocchio's spanning tree, mesh kinematics and contact-force balance, the
power balance, two-step = simultaneous, statics, the numba engines, URDF/MJCF export, the
CLI) run on it; here: the engines on its shipped trajectory."""
from __future__ import annotations

from pathlib import Path

import pytest

pytestmark = pytest.mark.slow      # compiles the generic and generated kernels

EXAMPLE = Path(__file__).resolve().parents[2] / "mechanisms" / "ur5-bevel-wrist.yaml"
TRAJECTORY = EXAMPLE.with_name("ur5-bevel-wrist-move.csv")


@pytest.mark.parametrize("engine", ["compiled", "generated"])
def test_engines_agree_on_the_shipped_trajectory(engine):
    import numpy as np
    import grmtool
    from grmtool.analysis.results import disagreement
    from grmtool.trajectory import read_trajectory_csv
    mech = grmtool.load_mechanism(EXAMPLE)
    traj = read_trajectory_csv(TRAJECTORY, mech.primary_joint_names)
    ref = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, engine="numpy")
    got = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, engine=engine)
    assert max(disagreement(got, ref).values()) < 1e-12
    np.testing.assert_allclose(got.potential_energy, ref.potential_energy, rtol=1e-12)
