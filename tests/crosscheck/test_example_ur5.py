"""The worked example docs/examples/ur5-bevel-wrist.yaml (an imported UR5 with a bevel-gear
wrist drive, docs/example-ur5-wrist.md) passes the checks every shipped mechanism passes:
Pinocchio's spanning tree (spec check 5), mesh kinematics and contact-force balance, the
power balance, two-step = simultaneous, statics, the numba engines, URDF/MJCF export.
It lives in docs/ rather than mechanisms/, so the checks are called here by name."""
from __future__ import annotations

from pathlib import Path

import pytest

from . import test_export as EX
from . import test_pinocchio as TP
from . import test_power_and_methods as PM
from . import test_statics as ST

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "ur5-bevel-wrist.yaml"
TRAJECTORY = EXAMPLE.with_name("ur5-bevel-wrist-move.csv")


@pytest.mark.parametrize("with_load", [False, True])
def test_tree_dynamics_maps_to_motors(tmp_path, with_load):
    TP.test_tree_dynamics_maps_to_motors(EXAMPLE, tmp_path, with_load)


def test_mesh_kinematics_and_forces(tmp_path):
    TP.test_mesh_velocities_match(EXAMPLE)
    TP.test_pitch_point_geometry(EXAMPLE)
    TP.test_contact_forces_balance_tree(EXAMPLE, tmp_path)
    TP.test_separating_force_geometry(EXAMPLE)


@pytest.mark.parametrize("with_load", [False, True])
def test_power_methods_and_statics(tmp_path, with_load):
    PM.test_power_residual(EXAMPLE, tmp_path, with_load)
    PM.test_two_step_equals_simultaneous(EXAMPLE, tmp_path, with_load)
    ST.test_statics_virtual_work(EXAMPLE, tmp_path, with_load)


def test_energies_against_pinocchio(tmp_path):
    PM.test_energies_and_motor_power_against_pinocchio(EXAMPLE)
    PM.test_power_balance_by_energy_rate(EXAMPLE, tmp_path)


def test_export(tmp_path):
    EX.test_urdf_export_loads_in_pinocchio_with_tree_torques(EXAMPLE, tmp_path)
    EX.test_mjcf_export_body_poses_equal_grmtool_kinematics(EXAMPLE, tmp_path)


@pytest.mark.parametrize("engine", ["compiled", "generated"])
def test_engines_agree_on_the_shipped_trajectory(engine):
    import numpy as np
    import grmtool
    from grmtool.results import disagreement
    from grmtool.trajectory import read_trajectory_csv
    mech = grmtool.load_mechanism(EXAMPLE)
    traj = read_trajectory_csv(TRAJECTORY, mech.primary_joint_names)
    ref = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, engine="numpy")
    got = grmtool.inverse_dynamics(mech, traj.theta, traj.theta_d, traj.theta_dd, engine=engine)
    assert max(disagreement(got, ref).values()) < 1e-12
    np.testing.assert_allclose(got.potential_energy, ref.potential_energy, rtol=1e-12)
