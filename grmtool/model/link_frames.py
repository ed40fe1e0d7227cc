"""The kinematic constants of every link frame from the file's joints (D-H parameters, or
origin and axis), in radians and SI: the internal D-H-like frames, the reference pose and
the joint axis lines at it.
"""
from __future__ import annotations

import numpy as np

from .context import CompileContext
from .frames import (axis_frame, dh_origin_in_child, dh_rotation, dh_transform,
                     homogeneous, inverse_transform, rot_x, rot_z, rpy_matrix)
from .topology import Line3



def dh_frames(ctx: CompileContext, order: list[str], n: int, joint_of: dict[str, str]):
    spec = ctx.spec
    L = len(order)
    theta_offset = np.zeros(L)
    rx = np.tile(np.eye(3), (L, 1, 1))
    p_child = np.zeros((L, 3))
    fixed_rot = np.tile(np.eye(3), (L, 1, 1))
    fixed_origin = np.zeros((L, 3))
    for i in range(1, L):
        dh = spec.joints[joint_of[order[i]]].dh
        a, alpha, d, theta = dh.a, dh.alpha * ctx.to_rad, dh.d, dh.theta * ctx.to_rad
        if i <= n:
            theta_offset[i] = theta
            rx[i] = rot_x(alpha)
            p_child[i] = dh_origin_in_child(a, alpha, d)
        else:
            T = dh_transform(a, alpha, d, theta)
            fixed_rot[i], fixed_origin[i] = T[:3, :3], T[:3, 3]
    return theta_offset, rx, p_child, fixed_rot, fixed_origin


def joint_split(ctx: CompileContext, jname: str, primary: bool) -> tuple[np.ndarray, np.ndarray]:
    """(P, F) of a joint: U_child(q) = U_parent P Rz(q) F, where P places the joint's raw
    frame (z along the axis, x the child frame's x made perpendicular to it) in the
    parent's file frame and F is the child's file frame in that raw frame (4x4 each)."""
    joint = ctx.spec.joints[jname]
    if joint.dh is not None:
        dh = joint.dh
        a, alpha, d, theta = dh.a, dh.alpha * ctx.to_rad, dh.d, dh.theta * ctx.to_rad
        if primary:
            return homogeneous(rot_z(theta), np.zeros(3)), dh_transform(a, alpha, d, 0.0)
        return dh_transform(a, alpha, d, theta), np.eye(4)
    xyz = np.array(joint.origin.xyz if joint.origin else [0.0] * 3, dtype=float)
    rpy = np.array(joint.origin.rpy if joint.origin else [0.0] * 3, dtype=float) * ctx.to_rad
    K = axis_frame(np.array(joint.axis, dtype=float))
    return homogeneous(rpy_matrix(rpy), xyz) @ homogeneous(K, np.zeros(3)), homogeneous(K.T, np.zeros(3))


def general_frames(ctx: CompileContext, order: list[str], n: int, joint_of: dict[str, str],
                    parent_of: dict[str, str]):
    """Internal D-H-like frames N_i = U_i E_i for a file with joints placed by origin and
    axis (docs/formats.md, "Joint frames"): N_i has its z along the next primary joint's
    axis, its origin on it and its x along joint i's frame x (perpendicular to joint i's
    axis and to the next one's: their common normal, or the child frame's x made
    perpendicular to the axis where the two are parallel). Returns the kinematic
    constants of :func:`dh_frames`, E (L, 4, 4) and the distance of each joint's bearing
    centre along its axis from the internal origin it turns about (L-1,)."""
    L = len(order)
    index = {name: i for i, name in enumerate(order)}
    split = {i: joint_split(ctx, joint_of[order[i]], i <= n) for i in range(1, L)}
    # joint frame x of each primary joint, as the angle beta about its raw z
    beta = np.zeros(L)
    for i in range(1, n + 1):
        P, F = split[i]
        x0 = F[:3, :3] @ np.array([1.0, 0.0, 0.0])
        x0 = x0 - x0[2] * np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(x0) < 1e-6:
            x0 = F[:3, :3] @ np.array([0.0, 1.0, 0.0])
            x0[2] = 0.0
        x0 /= np.linalg.norm(x0)
        x = x0
        if i < n:
            nxt = F[:3, :3] @ split[i + 1][0][:3, 2]          # next axis, raw-frame coords
            c = np.cross([0.0, 0.0, 1.0], nxt)
            if np.linalg.norm(c) > 1e-9:
                c /= np.linalg.norm(c)
                x = c if np.dot(c, x0) >= 0 else -c
        beta[i] = np.arctan2(x[1], x[0])
    E = np.tile(np.eye(4), (L, 1, 1))
    # base: z along joint 1's axis, origin on it nearest the file's base origin (so the
    # two coincide when the axis passes through it), x the base's x made perpendicular
    P1 = split[1][0]
    z1, p1 = P1[:3, 2], P1[:3, 3]
    E[0] = homogeneous(axis_frame(z1), p1 - np.dot(p1, z1) * z1)
    for i in range(1, n):
        P, F = split[i]
        x_in_child = F[:3, :3].T @ np.array([np.cos(beta[i]), np.sin(beta[i]), 0.0])
        Pn = split[i + 1][0]
        E[i] = homogeneous(axis_frame(Pn[:3, 2], x_in_child), Pn[:3, 3])
    # end effector: its file frame, whose x must be joint n's frame x
    P, F = split[n]
    x_n = F[:3, :3].T @ np.array([np.cos(beta[n]), np.sin(beta[n]), 0.0])
    if abs(x_n[0] - 1.0) > 1e-9:
        jname = joint_of[order[n]]
        raise ctx.fail(("joints", jname, "axis"), f"the end effector '{order[n]}' must have"
                       " its x axis perpendicular to its joint's axis (its frame carries the"
                       " payload and the loads, and the joint frame's x is taken from it):"
                       " turn the frame with the joint's origin rpy")
    for i in range(n + 1, L):
        E[i] = inverse_transform(split[i][1])
    theta_offset = np.zeros(L)
    rx = np.tile(np.eye(3), (L, 1, 1))
    p_child = np.zeros((L, 3))
    fixed_rot = np.tile(np.eye(3), (L, 1, 1))
    fixed_origin = np.zeros((L, 3))
    shift = np.zeros(L)
    for i in range(1, n + 1):
        P, F = split[i]
        # joint frame i at zero angle in N_{i-1}: a turn about z and a shift along it (the
        # bearing centre, the joint's origin, sits that far along the axis from o_{i-1})
        Z = inverse_transform(E[i - 1]) @ P @ homogeneous(rot_z(beta[i]), np.zeros(3))
        theta_offset[i] = np.arctan2(Z[1, 0], Z[0, 0])
        shift[i] = Z[2, 3]
        assert np.allclose(Z, homogeneous(rot_z(theta_offset[i]), [0.0, 0.0, shift[i]]), atol=1e-9)
        C = homogeneous(np.eye(3), [0.0, 0.0, shift[i]]) @ homogeneous(rot_z(-beta[i]), np.zeros(3)) @ F @ E[i]
        rx[i] = C[:3, :3]
        p_child[i] = C[:3, :3].T @ C[:3, 3]
    for i in range(n + 1, L):
        X = inverse_transform(E[index[parent_of[order[i]]]]) @ split[i][0]
        fixed_rot[i], fixed_origin[i] = X[:3, :3], X[:3, 3]
    return (theta_offset, rx, p_child, fixed_rot, fixed_origin), E, shift[1:]


def reference_pose(parent, n, theta_offset, rx, p_child, fixed_rot, fixed_origin):
    """World transforms (L, 4, 4) of every link frame with all joint variables zero."""
    L = len(parent)
    T = np.tile(np.eye(4), (L, 1, 1))
    for i in range(1, L):
        rel = np.eye(4)
        if i <= n:
            R = dh_rotation(theta_offset[i], 0.0) @ rx[i]
            rel[:3, :3], rel[:3, 3] = R, R @ p_child[i]
        else:
            rel[:3, :3], rel[:3, 3] = fixed_rot[i], fixed_origin[i]
        T[i] = T[parent[i]] @ rel
    return T


def reference_joint_lines(T: np.ndarray, parent: np.ndarray, n: int) -> list[Line3]:
    """World axis lines of every joint at the reference pose: a primary joint turns about
    its parent frame's z through its origin; a secondary one about its own frame's z."""
    out = []
    for i in range(1, len(parent)):
        F = T[parent[i]] if i <= n else T[i]
        out.append(Line3(F[:3, 3].copy(), F[:3, 2].copy()))
    return out
