"""Kinematics of every link over N samples (spec section 5; Eq. 2-5, 10-12).

Everything is expressed in the world frame (frame 0) and shaped (N, L, ...) with time as
the leading axis (one sample is N = 1). Gravity is folded in as v̇_0 = -g, so the
accelerations returned are "accelerations minus g" and m·a_com is the inertia force that
the applied forces (joints, meshes, loads) must supply.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.frames import rot_z
from ..model.mechanism import Mechanism


@dataclass(frozen=True)
class LinkMotion:
    """Motion of every link, world frame. Shapes (N, L, 3) unless noted.

    ``rot``: (N, L, 3, 3) link frame in the world (a secondary link's frame does not spin
    with it). ``omega``/``omega_dot``: angular velocity/acceleration of the body (a
    secondary link's includes its spin). ``origin``/``com``: positions; ``v_com``:
    velocity; ``a_com``: acceleration minus gravity. ``joint_rate``: (N, J) rates of every
    joint, [primary; secondary] = G θ̇.
    """

    rot: np.ndarray
    origin: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray
    v_origin: np.ndarray
    com: np.ndarray
    v_com: np.ndarray
    a_com: np.ndarray
    joint_rate: np.ndarray


def _rotate(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R (N, 3, 3) @ v (3,) or (N, 3) -> (N, 3)."""
    if v.ndim == 1:
        return R @ v
    return np.einsum("nij,nj->ni", R, v)


def link_motion(mech: Mechanism, theta: np.ndarray, theta_d: np.ndarray,
                theta_dd: np.ndarray) -> LinkMotion:
    """Forward recursion over links, vectorised over samples.

    theta, theta_d, theta_dd: (N, n) primary joint variables (rad, without the D-H
    offset), rates and accelerations.
    """
    theta = np.atleast_2d(theta)
    N, n = theta.shape
    L = mech.n_links
    rate = theta_d @ mech.G.T          # (N, J) every joint's rate
    acc = theta_dd @ mech.G.T
    rot = np.empty((N, L, 3, 3))
    origin = np.empty((N, L, 3))
    omega = np.empty((N, L, 3))
    omega_dot = np.empty((N, L, 3))
    v_o = np.empty((N, L, 3))
    a_o = np.empty((N, L, 3))
    rot[:, 0] = np.eye(3)
    origin[:, 0] = 0.0
    omega[:, 0] = omega_dot[:, 0] = v_o[:, 0] = 0.0
    a_o[:, 0] = -mech.gravity
    for i in range(1, L):
        p = mech.parent[i]
        Rp = rot[:, p]
        if i <= n:
            z = Rp[:, :, 2]
            rot[:, i] = Rp @ rot_z(mech.theta_offset[i] + theta[:, i - 1]) @ mech.rot_x_alpha[i]
            arm = _rotate(rot[:, i], mech.p_in_child[i])
            w_p = omega[:, p]
            omega[:, i] = w_p + rate[:, i - 1, None] * z
            omega_dot[:, i] = (omega_dot[:, p] + acc[:, i - 1, None] * z
                               + np.cross(w_p, rate[:, i - 1, None] * z))
            w_frame, wd_frame = omega[:, i], omega_dot[:, i]
        else:
            rot[:, i] = Rp @ mech.fixed_rot[i]
            arm = _rotate(Rp, mech.fixed_origin[i])
            w_frame, wd_frame = omega[:, p], omega_dot[:, p]      # the frame moves with the carrier
            z = rot[:, i, :, 2]
            omega[:, i] = w_frame + rate[:, i - 1, None] * z
            omega_dot[:, i] = (wd_frame + acc[:, i - 1, None] * z
                               + np.cross(w_frame, rate[:, i - 1, None] * z))
        origin[:, i] = origin[:, p] + arm
        v_o[:, i] = v_o[:, p] + np.cross(w_frame, arm)
        a_o[:, i] = (a_o[:, p] + np.cross(wd_frame, arm)
                     + np.cross(w_frame, np.cross(w_frame, arm)))
    com_arm = np.einsum("nlij,lj->nli", rot, mech.com_in_link)
    com = origin + com_arm
    v_com = v_o + np.cross(omega, com_arm)
    a_com = a_o + np.cross(omega_dot, com_arm) + np.cross(omega, np.cross(omega, com_arm))
    return LinkMotion(rot, origin, omega, omega_dot, v_o, com, v_com, a_com, rate)


def inertia_wrenches(mech: Mechanism, motion: LinkMotion) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 15-16 in the world frame: F* = m (a_com - g) and N* = I ω̇ + ω × I ω about the
    centre of mass. Returns (force, moment), each (N, L, 3)."""
    I_world = np.einsum("nlij,ljk,nlmk->nlim", motion.rot, mech.inertia_in_link, motion.rot)
    Iw = np.einsum("nlij,nlj->nli", I_world, motion.omega)
    Iwd = np.einsum("nlij,nlj->nli", I_world, motion.omega_dot)
    force = mech.mass[None, :, None] * motion.a_com
    moment = Iwd + np.cross(motion.omega, Iw)
    return force, moment


def joint_axes(mech: Mechanism, motion: LinkMotion) -> tuple[np.ndarray, np.ndarray]:
    """World axis of every joint: (direction (N, J, 3), point on it (N, J, 3)).

    Primary joint i turns about z_{i-1} through o_{i-1}; a secondary joint about its own
    frame's z through its origin."""
    n = mech.n_primary
    par = mech.parent[1:]
    direction = np.concatenate([motion.rot[:, par[:n]][..., 2], motion.rot[:, n + 1:][..., 2]], axis=1)
    point = np.concatenate([motion.origin[:, par[:n]], motion.origin[:, n + 1:]], axis=1)
    return direction, point


def joint_frames(mech: Mechanism, motion: LinkMotion) -> tuple[np.ndarray, np.ndarray]:
    """Joint (bearing) frames of spec section 2: rotation (N, J, 3, 3) and origin at the
    bearing centre (N, J, 3). Primary joint i: z = z_{i-1}, x = x_i; secondary: frame j."""
    n = mech.n_primary
    z, point = joint_axes(mech, motion)
    rot = np.array(motion.rot[:, 1:])                 # child frames
    x = rot[:, :n, :, 0]
    zp = z[:, :n]
    rot[:, :n] = np.stack([x, np.cross(zp, x), zp], axis=-1)
    centre = point + mech.bearing_offset[None, :, None] * z
    return rot, centre
