"""Rigid transforms of the distal Denavit-Hartenberg convention (Eq. 1, 6, 8, 12).

Batch functions over leading dimensions: angles of shape (...,) give rotations of shape
(..., 3, 3). Angles in rad, lengths in m.
"""
from __future__ import annotations

import numpy as np


def rot_z(theta: np.ndarray | float) -> np.ndarray:
    """Rotation about z by ``theta``: shape (..., 3, 3)."""
    c, s = np.cos(theta), np.sin(theta)
    out = np.zeros(np.shape(theta) + (3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def rot_x(alpha: float) -> np.ndarray:
    """Rotation about x by ``alpha``: (3, 3)."""
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def dh_rotation(theta, alpha: float) -> np.ndarray:
    """^{i-1}R_i of Eq. 1 = Rz(theta) Rx(alpha): shape (..., 3, 3)."""
    return rot_z(theta) @ rot_x(alpha)


def dh_origin_in_child(a: float, alpha: float, d: float) -> np.ndarray:
    """^i p_{i,i-1} of Eq. 6: the vector o_{i-1} -> o_i in frame i, shape (3,)."""
    return np.array([a, d * np.sin(alpha), d * np.cos(alpha)])


def dh_transform(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Homogeneous ^{i-1}T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha): (4, 4)."""
    T = np.eye(4)
    R = dh_rotation(theta, alpha)
    T[:3, :3] = R
    T[:3, 3] = R @ dh_origin_in_child(a, alpha, d)
    return T


# ---------------------------------------------------------------- URDF-style joint frames
def rpy_matrix(rpy) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), (3, 3), rad."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def matrix_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_matrix`: (roll, pitch, yaw) in rad, pitch in [-pi/2, pi/2]."""
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:            # gimbal lock: put it all in roll
        yaw = 0.0
        roll = np.arctan2(-R[1, 2], R[1, 1])
    else:
        yaw = np.arctan2(R[1, 0], R[0, 0])
        roll = np.arctan2(R[2, 1], R[2, 2])
    return np.array([roll, pitch, yaw])


def axis_frame(axis: np.ndarray, x_hint: np.ndarray | None = None) -> np.ndarray:
    """A rotation whose z column is the unit ``axis`` and whose x column is ``x_hint``
    (default the x axis of the frame the vectors are in) made perpendicular to the axis;
    the y axis of that frame when x is along the axis. Shape (3, 3)."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    for hint in ((x_hint,) if x_hint is not None else ()) + (np.array([1.0, 0.0, 0.0]),
                                                             np.array([0.0, 1.0, 0.0])):
        x = np.asarray(hint, dtype=float) - np.dot(hint, z) * z
        if np.linalg.norm(x) > 1e-6:
            break
    x = x / np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def homogeneous(R: np.ndarray, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def inverse_transform(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return homogeneous(R.T, -R.T @ p)
