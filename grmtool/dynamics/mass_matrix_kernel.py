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
    @njit(cache=True, inline="always")
    def _primary_rotation(rot, i, p, ang, rot_x_alpha, local):       # pragma: no cover
        """rot[i] = rot[p] Rz(ang) Rx(alpha_i): a primary link's orientation in the world
        (``local`` is scratch)."""
        c = np.cos(ang)
        sn = np.sin(ang)
        for b in range(3):
            local[0, b] = c * rot_x_alpha[i, 0, b] - sn * rot_x_alpha[i, 1, b]
            local[1, b] = sn * rot_x_alpha[i, 0, b] + c * rot_x_alpha[i, 1, b]
            local[2, b] = rot_x_alpha[i, 2, b]
        for a in range(3):
            for b in range(3):
                t = 0.0
                for k in range(3):
                    t += rot[p, a, k] * local[k, b]
                rot[i, a, b] = t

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
                    _primary_rotation(rot, i, p, theta_offset[i] + theta[s, i - 1],
                                      rot_x_alpha, local)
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


if HAVE_NUMBA:
    @njit(cache=True, inline="always")
    def _cross3(a0, a1, a2, b0, b1, b2):                            # pragma: no cover
        return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0

    @njit(cache=True, fastmath=False, boundscheck=False)
    def _tree_rnea_kernel(theta, rate, acc_all, n, parent, theta_offset, rot_x_alpha,
                          p_in_child, fixed_rot, fixed_origin, mass, com_in_link,
                          inertia_in_link, axis_frame, gravity, load_force, load_moment,
                          load_point, ee, out):                     # pragma: no cover
        """Tree joint torques (N, J) of the joint rates ``rate`` and accelerations
        ``acc_all`` (N, J) (= G θ̇, G θ̈): the formulas of kinematics.link_motion,
        inertia_wrenches, two_step.applied_wrench_about_origin and step1_rhs."""
        N = theta.shape[0]
        L = parent.shape[0]
        J = L - 1
        rot = np.zeros((L, 3, 3))
        org = np.zeros((L, 3))
        w = np.zeros((L, 3))
        wd = np.zeros((L, 3))
        vo = np.zeros((L, 3))
        ao = np.zeros((L, 3))
        f = np.zeros((L, 3))
        mo = np.zeros((L, 3))
        local = np.zeros((3, 3))
        Iw = np.zeros((3, 3))
        for k in range(3):
            rot[0, k, k] = 1.0
        for s in range(N):
            for a in range(3):
                ao[0, a] = -gravity[a]
            for i in range(1, L):
                p = parent[i]
                r = rate[s, i - 1]
                q2 = acc_all[s, i - 1]
                if i <= n:
                    _primary_rotation(rot, i, p, theta_offset[i] + theta[s, i - 1],
                                      rot_x_alpha, local)
                    z0, z1, z2 = rot[p, 0, 2], rot[p, 1, 2], rot[p, 2, 2]
                    x0, x1, x2 = _cross3(w[p, 0], w[p, 1], w[p, 2], r * z0, r * z1, r * z2)
                    w[i, 0] = w[p, 0] + r * z0
                    w[i, 1] = w[p, 1] + r * z1
                    w[i, 2] = w[p, 2] + r * z2
                    wd[i, 0] = wd[p, 0] + q2 * z0 + x0
                    wd[i, 1] = wd[p, 1] + q2 * z1 + x1
                    wd[i, 2] = wd[p, 2] + q2 * z2 + x2
                    arm0 = rot[i, 0, 0] * p_in_child[i, 0] + rot[i, 0, 1] * p_in_child[i, 1] + rot[i, 0, 2] * p_in_child[i, 2]
                    arm1 = rot[i, 1, 0] * p_in_child[i, 0] + rot[i, 1, 1] * p_in_child[i, 1] + rot[i, 1, 2] * p_in_child[i, 2]
                    arm2 = rot[i, 2, 0] * p_in_child[i, 0] + rot[i, 2, 1] * p_in_child[i, 1] + rot[i, 2, 2] * p_in_child[i, 2]
                    wf0, wf1, wf2 = w[i, 0], w[i, 1], w[i, 2]
                    wdf0, wdf1, wdf2 = wd[i, 0], wd[i, 1], wd[i, 2]
                else:
                    for a in range(3):
                        for b in range(3):
                            t = 0.0
                            for k in range(3):
                                t += rot[p, a, k] * fixed_rot[i, k, b]
                            rot[i, a, b] = t
                    arm0 = rot[p, 0, 0] * fixed_origin[i, 0] + rot[p, 0, 1] * fixed_origin[i, 1] + rot[p, 0, 2] * fixed_origin[i, 2]
                    arm1 = rot[p, 1, 0] * fixed_origin[i, 0] + rot[p, 1, 1] * fixed_origin[i, 1] + rot[p, 1, 2] * fixed_origin[i, 2]
                    arm2 = rot[p, 2, 0] * fixed_origin[i, 0] + rot[p, 2, 1] * fixed_origin[i, 1] + rot[p, 2, 2] * fixed_origin[i, 2]
                    wf0, wf1, wf2 = w[p, 0], w[p, 1], w[p, 2]
                    wdf0, wdf1, wdf2 = wd[p, 0], wd[p, 1], wd[p, 2]
                    z0, z1, z2 = rot[i, 0, 2], rot[i, 1, 2], rot[i, 2, 2]
                    x0, x1, x2 = _cross3(wf0, wf1, wf2, r * z0, r * z1, r * z2)
                    w[i, 0] = wf0 + r * z0
                    w[i, 1] = wf1 + r * z1
                    w[i, 2] = wf2 + r * z2
                    wd[i, 0] = wdf0 + q2 * z0 + x0
                    wd[i, 1] = wdf1 + q2 * z1 + x1
                    wd[i, 2] = wdf2 + q2 * z2 + x2
                org[i, 0] = org[p, 0] + arm0
                org[i, 1] = org[p, 1] + arm1
                org[i, 2] = org[p, 2] + arm2
                c0, c1, c2 = _cross3(wf0, wf1, wf2, arm0, arm1, arm2)
                vo[i, 0] = vo[p, 0] + c0
                vo[i, 1] = vo[p, 1] + c1
                vo[i, 2] = vo[p, 2] + c2
                d0, d1, d2 = _cross3(wdf0, wdf1, wdf2, arm0, arm1, arm2)
                e0, e1, e2 = _cross3(wf0, wf1, wf2, c0, c1, c2)
                ao[i, 0] = ao[p, 0] + d0 + e0
                ao[i, 1] = ao[p, 1] + d1 + e1
                ao[i, 2] = ao[p, 2] + d2 + e2
            # inertia wrenches, about the world origin
            for i in range(L):
                ca0 = rot[i, 0, 0] * com_in_link[i, 0] + rot[i, 0, 1] * com_in_link[i, 1] + rot[i, 0, 2] * com_in_link[i, 2]
                ca1 = rot[i, 1, 0] * com_in_link[i, 0] + rot[i, 1, 1] * com_in_link[i, 1] + rot[i, 1, 2] * com_in_link[i, 2]
                ca2 = rot[i, 2, 0] * com_in_link[i, 0] + rot[i, 2, 1] * com_in_link[i, 1] + rot[i, 2, 2] * com_in_link[i, 2]
                d0, d1, d2 = _cross3(wd[i, 0], wd[i, 1], wd[i, 2], ca0, ca1, ca2)
                c0, c1, c2 = _cross3(w[i, 0], w[i, 1], w[i, 2], ca0, ca1, ca2)
                e0, e1, e2 = _cross3(w[i, 0], w[i, 1], w[i, 2], c0, c1, c2)
                m = mass[i]
                F0 = m * (ao[i, 0] + d0 + e0)
                F1 = m * (ao[i, 1] + d1 + e1)
                F2 = m * (ao[i, 2] + d2 + e2)
                for a in range(3):
                    for b in range(3):
                        t = 0.0
                        for k in range(3):
                            for l in range(3):
                                t += rot[i, a, k] * inertia_in_link[i, k, l] * rot[i, b, l]
                        Iw[a, b] = t
                Iw0 = Iw[0, 0] * w[i, 0] + Iw[0, 1] * w[i, 1] + Iw[0, 2] * w[i, 2]
                Iw1 = Iw[1, 0] * w[i, 0] + Iw[1, 1] * w[i, 1] + Iw[1, 2] * w[i, 2]
                Iw2 = Iw[2, 0] * w[i, 0] + Iw[2, 1] * w[i, 1] + Iw[2, 2] * w[i, 2]
                g0, g1, g2 = _cross3(w[i, 0], w[i, 1], w[i, 2], Iw0, Iw1, Iw2)
                N0 = Iw[0, 0] * wd[i, 0] + Iw[0, 1] * wd[i, 1] + Iw[0, 2] * wd[i, 2] + g0
                N1 = Iw[1, 0] * wd[i, 0] + Iw[1, 1] * wd[i, 1] + Iw[1, 2] * wd[i, 2] + g1
                N2 = Iw[2, 0] * wd[i, 0] + Iw[2, 1] * wd[i, 1] + Iw[2, 2] * wd[i, 2] + g2
                q0, q1, q2 = _cross3(org[i, 0] + ca0, org[i, 1] + ca1, org[i, 2] + ca2, F0, F1, F2)
                f[i, 0], f[i, 1], f[i, 2] = F0, F1, F2
                mo[i, 0], mo[i, 1], mo[i, 2] = N0 + q0, N1 + q1, N2 + q2
            # the environment's load on the end effector
            fl0 = rot[ee, 0, 0] * load_force[0] + rot[ee, 0, 1] * load_force[1] + rot[ee, 0, 2] * load_force[2]
            fl1 = rot[ee, 1, 0] * load_force[0] + rot[ee, 1, 1] * load_force[1] + rot[ee, 1, 2] * load_force[2]
            fl2 = rot[ee, 2, 0] * load_force[0] + rot[ee, 2, 1] * load_force[1] + rot[ee, 2, 2] * load_force[2]
            ml0 = rot[ee, 0, 0] * load_moment[0] + rot[ee, 0, 1] * load_moment[1] + rot[ee, 0, 2] * load_moment[2]
            ml1 = rot[ee, 1, 0] * load_moment[0] + rot[ee, 1, 1] * load_moment[1] + rot[ee, 1, 2] * load_moment[2]
            ml2 = rot[ee, 2, 0] * load_moment[0] + rot[ee, 2, 1] * load_moment[1] + rot[ee, 2, 2] * load_moment[2]
            pl0 = org[ee, 0] + rot[ee, 0, 0] * load_point[0] + rot[ee, 0, 1] * load_point[1] + rot[ee, 0, 2] * load_point[2]
            pl1 = org[ee, 1] + rot[ee, 1, 0] * load_point[0] + rot[ee, 1, 1] * load_point[1] + rot[ee, 1, 2] * load_point[2]
            pl2 = org[ee, 2] + rot[ee, 2, 0] * load_point[0] + rot[ee, 2, 1] * load_point[1] + rot[ee, 2, 2] * load_point[2]
            c0, c1, c2 = _cross3(pl0, pl1, pl2, fl0, fl1, fl2)
            f[ee, 0] -= fl0
            f[ee, 1] -= fl1
            f[ee, 2] -= fl2
            mo[ee, 0] -= c0 + ml0
            mo[ee, 1] -= c1 + ml1
            mo[ee, 2] -= c2 + ml2
            # subtree sums, leaves up; joint torques about each axis
            for i in range(L - 1, 0, -1):
                p = parent[i]
                for a in range(3):
                    f[p, a] += f[i, a]
                    mo[p, a] += mo[i, a]
            for j in range(J):
                fr = axis_frame[j]
                c = j + 1
                z0, z1, z2 = rot[fr, 0, 2], rot[fr, 1, 2], rot[fr, 2, 2]
                c0, c1, c2 = _cross3(org[fr, 0], org[fr, 1], org[fr, 2], f[c, 0], f[c, 1], f[c, 2])
                out[s, j] = z0 * (mo[c, 0] - c0) + z1 * (mo[c, 1] - c1) + z2 * (mo[c, 2] - c2)


def tree_rnea_compiled(mech, theta: np.ndarray, theta_d: np.ndarray, theta_dd: np.ndarray,
                       gravity: np.ndarray, load_force: np.ndarray, load_moment: np.ndarray
                       ) -> np.ndarray:
    """τ_tree (N, J) by the compiled kernel (constant end-effector load only)."""
    n, J = mech.n_primary, mech.n_joints
    axis_frame = np.array([mech.parent[j + 1] if j < n else j + 1 for j in range(J)],
                          dtype=np.int64)
    G = np.asarray(mech.G, dtype=np.float64)
    out = np.empty((theta.shape[0], J))
    f64 = np.float64
    _tree_rnea_kernel(np.ascontiguousarray(theta, dtype=f64),
                      np.ascontiguousarray(theta_d @ G.T), np.ascontiguousarray(theta_dd @ G.T),
                      n, np.asarray(mech.parent, dtype=np.int64),
                      np.ascontiguousarray(mech.theta_offset, dtype=f64),
                      np.ascontiguousarray(mech.rot_x_alpha), np.ascontiguousarray(mech.p_in_child),
                      np.ascontiguousarray(mech.fixed_rot), np.ascontiguousarray(mech.fixed_origin),
                      np.ascontiguousarray(mech.mass, dtype=f64),
                      np.ascontiguousarray(mech.com_in_link),
                      np.ascontiguousarray(mech.inertia_in_link), axis_frame,
                      np.ascontiguousarray(gravity, dtype=f64),
                      np.ascontiguousarray(load_force, dtype=f64),
                      np.ascontiguousarray(load_moment, dtype=f64),
                      np.ascontiguousarray(mech.load_point, dtype=f64), int(mech.end_effector), out)
    return out
