"""Reducers in the two-step method: their step-1 unknowns and their torques in step 2.

Step 1 solves the output torque ``tau`` of every reducer with the tangential mesh forces
and the motor torques (the last r columns of ``mech.step1_matrix``). In step 2 each
reducer's torque triple (model/reducers.py) is applied to its output, input and housing
like the mesh forces: subtracted from the links' inertia-minus-load wrenches before the
subtree sums, so the joint reactions around the reducer follow as for any other link.
"""
from __future__ import annotations

import numpy as np

from ..model.mechanism import Mechanism
from ..model.reducers import torques_world
from .kinematics import LinkMotion


def output_torque(mech: Mechanism, x: np.ndarray) -> np.ndarray:
    """(N, r) output torques from the step-1 unknowns [t (m), xi (n_act), tau (r)]."""
    return x[:, mech.gears.count + mech.n_actuators:]


def apply_torques(mech: Mechanism, motion: LinkMotion, moment: np.ndarray,
                  tau: np.ndarray) -> None:
    """Subtract every reducer's torques on its three links from ``moment`` (N, L, 3) in place."""
    rs = mech.reducers
    if not rs.count:
        return
    on_out, on_in, on_h = torques_world(mech, motion)
    for r in range(rs.count):
        moment[:, rs.link_out[r]] -= tau[:, r, None] * on_out[:, r]
        moment[:, rs.link_in[r]] -= tau[:, r, None] * on_in[:, r]
        moment[:, rs.housing[r]] -= tau[:, r, None] * on_h[:, r]


REDUCER_FIELDS = ("output_torque", "input_torque", "input_speed", "output_speed",
                  "housing_torque")


def reducer_table(mech: Mechanism, tau: np.ndarray, joint_rate: np.ndarray,
                  loss_couple: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Per reducer, (N, r) each: the output torque (the reducer's torque on the output
    about the output's joint axis, N m), the input torque (its torque on the input about
    the input's axis, -tau/N), the input and output speeds relative to the housing (rad/s,
    about each link's axis, from the joint rates), and the housing reaction torque (the
    reducer's torque on the housing about the output's axis direction). With the loss
    couples ``loss_couple`` c (N, r) of lossy reducers (dynamics/friction.py) the input
    torque is -tau/N + c, the housing's gains -c u_in.u_out, and ``loss`` = -c omega_in (W)."""
    rs = mech.reducers
    _, c_h = rs.torque_coefficients()
    housing_factor = np.einsum("ri,ri->r", c_h, rs.axis_out_in_housing)
    input_speed = joint_rate @ rs.rotation_in.T
    out = {"output_torque": np.asarray(tau), "input_torque": -tau / rs.ratio,
           "input_speed": input_speed,
           "output_speed": joint_rate @ rs.rotation_out.T,
           "housing_torque": tau * housing_factor}
    if loss_couple is not None:
        cos_io = np.einsum("ri,ri->r", rs.axis_in_in_housing, rs.axis_out_in_housing)
        out["input_torque"] = out["input_torque"] + loss_couple
        out["housing_torque"] = out["housing_torque"] - loss_couple * cos_io
        out["loss"] = -loss_couple * input_speed
    return out

