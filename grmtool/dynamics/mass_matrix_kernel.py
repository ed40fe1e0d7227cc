"""The composite-rigid-body mass matrix of :mod:`mass_matrix` as one compiled pass per
sample (numba), the same formulas as the numpy reference ``_tree_mass_matrix_cf``:
link placements, each body's (mass, first moment, inertia) about the world origin,
composite bodies leaves up, ``H_kj = s_kᵀ (I_c s_j)`` for the joints k on j's path, then
``M = Gᵀ H G``. Tested equal to the numpy path (and so to the oracles) to round-off.
"""
from __future__ import annotations

import numpy as np

try:
    from numba import njit
    HAVE_NUMBA = True
except ImportError:          # pragma: no cover - numba is a dependency; numpy remains
    HAVE_NUMBA = False


if HAVE_NUMBA:
    @njit(cache=True, fastmath=False, boundscheck=False)
    def _mass_matrix_kernel(theta, n, parent, theta_offset, rot_x_alpha, p_in_child, fixed_rot,
                            fixed_origin, mass, com_in_link, inertia_in_link, axis_frame,
                            on_path, G, out):                       # pragma: no cover (compiled)
        N = theta.shape[0]
        L = parent.shape[0]
        J = L - 1
        rot = np.zeros((L, 3, 3))
        org = np.zeros((L, 3))
        hc = np.zeros((L, 3))
        IO = np.zeros((L, 3, 3))
        mc = np.zeros(L)
        z = np.zeros((J, 3))
        v = np.zeros((J, 3))
        H = np.zeros((J, J))
        local = np.zeros((3, 3))
        RI = np.zeros((3, 3))
        com = np.zeros(3)
        for k in range(3):
            rot[0, k, k] = 1.0
        for s in range(N):
            # placements
            for i in range(1, L):
                p = parent[i]
                if i <= n:
                    ang = theta_offset[i] + theta[s, i - 1]
                    c = np.cos(ang)
                    sn = np.sin(ang)
                    for b in range(3):
                        local[0, b] = c * rot_x_alpha[i, 0, b] - sn * rot_x_alpha[i, 1, b]
                        local[1, b] = sn * rot_x_alpha[i, 0, b] + c * rot_x_alpha[i, 1, b]
                        local[2, b] = rot_x_alpha[i, 2, b]
                    for a in range(3):
                        for b in range(3):
                            acc = 0.0
                            for k in range(3):
                                acc += rot[p, a, k] * local[k, b]
                            rot[i, a, b] = acc
                    for a in range(3):
                        acc = 0.0
                        for k in range(3):
                            acc += rot[i, a, k] * p_in_child[i, k]
                        org[i, a] = org[p, a] + acc
                else:
                    for a in range(3):
                        for b in range(3):
                            acc = 0.0
                            for k in range(3):
                                acc += rot[p, a, k] * fixed_rot[i, k, b]
                            rot[i, a, b] = acc
                    for a in range(3):
                        acc = 0.0
                        for k in range(3):
                            acc += rot[p, a, k] * fixed_origin[i, k]
                        org[i, a] = org[p, a] + acc
            # bodies about the world origin
            for i in range(L):
                m = mass[i]
                mc[i] = m
                for a in range(3):
                    acc = 0.0
                    for k in range(3):
                        acc += rot[i, a, k] * com_in_link[i, k]
                    com[a] = org[i, a] + acc
                    hc[i, a] = m * com[a]
                for a in range(3):
                    for b in range(3):
                        acc = 0.0
                        for k in range(3):
                            acc += rot[i, a, k] * inertia_in_link[i, k, b]
                        RI[a, b] = acc
                cc = com[0] * com[0] + com[1] * com[1] + com[2] * com[2]
                for a in range(3):
                    for b in range(3):
                        acc = 0.0
                        for k in range(3):
                            acc += RI[a, k] * rot[i, b, k]
                        IO[i, a, b] = acc - m * com[a] * com[b]
                    IO[i, a, a] += m * cc
            # composites, leaves up
            for i in range(L - 1, 0, -1):
                p = parent[i]
                mc[p] += mc[i]
                for a in range(3):
                    hc[p, a] += hc[i, a]
                    for b in range(3):
                        IO[p, a, b] += IO[i, a, b]
            # joint twists
            for j in range(J):
                f = axis_frame[j]
                for a in range(3):
                    z[j, a] = rot[f, a, 2]
                v[j, 0] = org[f, 1] * z[j, 2] - org[f, 2] * z[j, 1]
                v[j, 1] = org[f, 2] * z[j, 0] - org[f, 0] * z[j, 2]
                v[j, 2] = org[f, 0] * z[j, 1] - org[f, 1] * z[j, 0]
            # H
            for j in range(J):
                c = j + 1
                h0, h1, h2 = hc[c, 0], hc[c, 1], hc[c, 2]
                z0, z1, z2 = z[j, 0], z[j, 1], z[j, 2]
                v0, v1, v2 = v[j, 0], v[j, 1], v[j, 2]
                a0 = IO[c, 0, 0] * z0 + IO[c, 0, 1] * z1 + IO[c, 0, 2] * z2 + (h1 * v2 - h2 * v1)
                a1 = IO[c, 1, 0] * z0 + IO[c, 1, 1] * z1 + IO[c, 1, 2] * z2 + (h2 * v0 - h0 * v2)
                a2 = IO[c, 2, 0] * z0 + IO[c, 2, 1] * z1 + IO[c, 2, 2] * z2 + (h0 * v1 - h1 * v0)
                l0 = mc[c] * v0 + (z1 * h2 - z2 * h1)
                l1 = mc[c] * v1 + (z2 * h0 - z0 * h2)
                l2 = mc[c] * v2 + (z0 * h1 - z1 * h0)
                for k in range(J):
                    if on_path[j, k]:
                        val = (z[k, 0] * a0 + z[k, 1] * a1 + z[k, 2] * a2
                               + v[k, 0] * l0 + v[k, 1] * l1 + v[k, 2] * l2)
                        H[k, j] = val
                        H[j, k] = val
                    elif not on_path[k, j]:
                        H[k, j] = 0.0
                        H[j, k] = 0.0
            # M = Gᵀ H G, symmetric
            for a in range(n):
                for b in range(a, n):
                    acc = 0.0
                    for j in range(J):
                        gj = G[j, a]
                        if gj != 0.0:
                            for k in range(J):
                                acc += gj * H[j, k] * G[k, b]
                    out[s, a, b] = acc
                    out[s, b, a] = acc


def mass_matrix_compiled(mech, theta: np.ndarray, ancestors) -> np.ndarray:
    """M (N, n, n) by the compiled kernel (``ancestors``: per joint, the joints on its
    path from the base, itself included)."""
    n, J = mech.n_primary, mech.n_joints
    on_path = np.zeros((J, J), dtype=np.bool_)
    for j, path in enumerate(ancestors):
        on_path[j, list(path)] = True
    axis_frame = np.array([mech.parent[j + 1] if j < n else j + 1 for j in range(J)],
                          dtype=np.int64)
    out = np.empty((theta.shape[0], n, n))
    _mass_matrix_kernel(np.ascontiguousarray(theta, dtype=np.float64), n,
                        np.asarray(mech.parent, dtype=np.int64),
                        np.ascontiguousarray(mech.theta_offset, dtype=np.float64),
                        np.ascontiguousarray(mech.rot_x_alpha), np.ascontiguousarray(mech.p_in_child),
                        np.ascontiguousarray(mech.fixed_rot), np.ascontiguousarray(mech.fixed_origin),
                        np.ascontiguousarray(mech.mass, dtype=np.float64),
                        np.ascontiguousarray(mech.com_in_link),
                        np.ascontiguousarray(mech.inertia_in_link), axis_frame, on_path,
                        np.ascontiguousarray(mech.G, dtype=np.float64), out)
    return out
