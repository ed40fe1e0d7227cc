"""Independent references for the property tests, built from the raw mechanism data only.

The spanning tree is the Pinocchio model of ``crosscheck.pin_tree`` (built from the raw
YAML with the spec's frame conventions, no grmtool code). On top of it:

* ``tree_kinematics``: G = [I; B] from the mesh condition alone: at each typed contact
  point p the material points of the two gears move together, v_j(p) = v_k(p). Each
  gear's motion relative to the carrier is a rotation about an axis in the plane of the
  two axes and p, so the three components reduce to one independent equation per mesh;
  the stacked (3m x J) system is solved for the secondary rates by least squares and its
  residual is returned (zero for consistent geometry).
* ``static_torques``: tau = dV/dtheta - W by 5-point central differences of Pinocchio's
  potential on q = G theta and of the end-effector placement (load virtual work).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

from crosscheck.pin_tree import Tree, build_tree  # noqa: F401  (re-exported)

H_FD = 1e-3
STENCIL = ((-2, 1.0 / 12), (-1, -8.0 / 12), (1, 8.0 / 12), (2, -1.0 / 12))


def joint_order(tree: Tree) -> list[str]:
    """Primary joints in chain order, then the secondary joints in file order."""
    prim = list(tree.primary_joints)
    return prim + [j for j in tree.raw["joints"] if j not in set(prim)]


def _point_jacobian(tree: Tree, link: str, p: np.ndarray) -> np.ndarray:
    """(3, nv) world velocity of the material point of ``link`` at world point p
    (computeJointJacobians must have been run)."""
    if link == tree.base:
        return np.zeros((3, tree.model.nv))
    J = pin.getJointJacobian(tree.model, tree.data, tree.link_jid[link], pin.ReferenceFrame.WORLD)
    # WORLD: linear part is the velocity of the material point at the world origin
    return J[:3] - pin.skew(p) @ J[3:]


def tree_kinematics(tree: Tree) -> tuple[list[str], np.ndarray, np.ndarray, float]:
    """(joint names, G (J, n), A (n, n_act) in file order of the actuators, relative
    residual of the mesh equations)."""
    raw = tree.raw
    names = joint_order(tree)
    n = len(tree.primary_joints)
    q0 = np.zeros(tree.model.nq)
    pin.computeJointJacobians(tree.model, tree.data, q0)
    pin.framesForwardKinematics(tree.model, tree.data, q0)
    idx = tree.index(names)
    rows = []
    for g in (raw.get("gears") or {}).values():
        a, b = g["links"]
        Mc = tree.link_placement(g["carrier"])
        p = Mc.act(np.asarray(g["contact"], dtype=float))
        rows.append((_point_jacobian(tree, a, p) - _point_jacobian(tree, b, p))[:, idx])
    for r in (raw.get("reducers") or {}).values():
        # (w_in - w_h) . u_in = N (w_out - w_h) . u_out, angular Jacobians in the world
        def w(link):
            if link == tree.base:
                return np.zeros(tree.model.nv)
            return pin.getJointJacobian(tree.model, tree.data, tree.link_jid[link],
                                        pin.ReferenceFrame.WORLD)[3:]
        u_in, u_out = (tree.reducer_axis(r[k], r["housing"]) for k in ("input", "output"))
        h = w(r["housing"])
        row = u_in @ (w(r["input"]) - h) - float(r["ratio"]) * (u_out @ (w(r["output"]) - h))
        rows.append(row[None, idx])
    if rows:
        C = np.vstack(rows)
        Cp, Cs = C[:, :n], C[:, n:]
        B, *_ = np.linalg.lstsq(Cs, -Cp, rcond=None)
        resid = float(np.abs(Cs @ B + Cp).max() / max(np.abs(C).max(), 1e-300))
    else:
        B, resid = np.zeros((0, n)), 0.0
    G = np.vstack([np.eye(n), B])
    act_rows = [names.index(act["joint"]) for act in raw["actuators"].values()]
    A = G[act_rows].T
    return names, G, A, resid


def tree_motor_torques(tree: Tree, names, G, A, theta, theta_d, theta_dd,
                       extra_f=None, extra_m=None) -> np.ndarray:
    """xi = A^{-1} G^T tau_tree per sample, tau_tree = rnea of the tree on q = G theta."""
    N = len(theta)
    out = np.zeros((N, A.shape[1]))
    for s in range(N):
        fext = tree.load_fext(None if extra_f is None else extra_f[s],
                              None if extra_m is None else extra_m[s])
        tau = tree.rnea(names, G @ theta[s], G @ theta_d[s], G @ theta_dd[s], fext)
        out[s] = np.linalg.solve(A, G.T @ tau)
    return out


def potential(tree: Tree, names, G, theta) -> float:
    """V = -sum m g . c (zero at the base origin), body by body (Pinocchio's
    centerOfMass divides by the total mass, which may be zero here)."""
    tree.forward(names, G @ theta)
    g = tree.model.gravity.linear
    V = 0.0
    for jid in range(1, tree.model.njoints):
        Y = tree.model.inertias[jid]
        V -= Y.mass * float(np.dot(g, tree.data.oMi[jid].act(Y.lever)))
    return V


def static_torques(tree: Tree, names, G, theta) -> tuple[np.ndarray, float]:
    """(tau (n,), energy scale E) at one pose: tau_i = dV/dtheta_i - W_i.

    E = sum m |g| (|c| + R) + |F| (|p| + R) + |M| with R the largest distance of a primary
    frame origin from the base origin: a bound on every joint's gravity and load moment,
    hence on |tau| and on the derivatives of V that the stencil's error involves.
    """
    n = len(theta)
    f, m, p = tree.load_wrench()
    tree.forward(names, G @ theta)
    M0 = tree.link_placement(tree.end_effector)
    F_w, M_w = M0.rotation @ f, M0.rotation @ m
    R = max(np.linalg.norm(tree.link_placement(l).translation) for l in tree.chain_links)
    g = float(np.linalg.norm(tree.model.gravity.linear))
    E = 0.0
    for jid in range(1, tree.model.njoints):
        Y = tree.model.inertias[jid]
        E += Y.mass * g * (np.linalg.norm(tree.data.oMi[jid].act(Y.lever)) + R)
    E += np.linalg.norm(f) * (np.linalg.norm(M0.act(p)) + R) + np.linalg.norm(m)
    tau = np.zeros(n)
    for i in range(n):
        dV, dp, dphi = 0.0, np.zeros(3), np.zeros(3)
        for k, w in STENCIL:
            th = theta.copy()
            th[i] += k * H_FD
            dV += w * potential(tree, names, G, th)
            tree.forward(names, G @ th)
            Mk = tree.link_placement(tree.end_effector)
            dp += w * Mk.act(p)
            dphi += w * pin.log3(Mk.rotation @ M0.rotation.T)
        tau[i] = (dV - F_w @ dp - M_w @ dphi) / H_FD
    return tau, E


# ---- mesh frames and the balance of the tree under the reported forces -----------------

def _ancestors(tree: Tree, link: str) -> list[str]:
    out = [link]
    while out[-1] != tree.base:
        out.append(tree.joint_parent[tree.joint_of_link[out[-1]]])
    return out


def gear_axis_joint(tree: Tree, carrier: str, link: str) -> str:
    """The joint whose axis is ``link``'s gear axis in a pair carried by ``carrier``: the
    link's own joint when it lies on the tree path from the carrier, else (the link is an
    ancestor of the carrier) the joint of that path hanging from the link. By the coaxial
    condition every joint on the path has this axis; this picks its direction."""
    up = _ancestors(tree, carrier)
    if link not in up:
        return tree.joint_of_link[link]
    below = up[up.index(link) - 1]          # the path's link just below ``link``
    return tree.joint_of_link[below]


def joint_axis_world(tree: Tree, joint: str) -> tuple[np.ndarray, np.ndarray]:
    M = tree.data.oMi[tree.joint_id[joint]]
    return M.translation.copy(), M.rotation[:, 2].copy()


def mesh_frames(tree: Tree, names, q) -> list[dict]:
    """Per gear pair (file order), at tree pose q: pitch point p, the mesh frame (x from
    j's gear centre to p, z along j's gear axis, y = z x x), both axes, world frame.
    j is the link listed first."""
    tree.forward(names, q)
    out = []
    for g in (tree.raw.get("gears") or {}).values():
        lj, lk = g["links"]
        c = g["carrier"]
        p = tree.link_placement(c).act(np.asarray(g["contact"], dtype=float))
        oj, zj = joint_axis_world(tree, gear_axis_joint(tree, c, lj))
        ok, zk = joint_axis_world(tree, gear_axis_joint(tree, c, lk))
        cj = oj + np.dot(p - oj, zj) * zj
        x = (p - cj) / np.linalg.norm(p - cj)
        out.append({"j": lj, "k": lk, "p": p, "x": x, "y": np.cross(zj, x), "z": zj,
                    "oj": oj, "zj": zj, "ok": ok, "zk": zk})
    return out


def tree_balance(tree: Tree, names, q, v, a, mesh_force_world: list[np.ndarray],
                 frames: list[dict], extra_f=None, extra_m=None):
    """rnea of the tree under the load and the given contact forces (on j; -F on k).
    Returns (tau (J,), joint force (J, 3), joint moment (J, 3)) in grmtool's joint frames:
    primary joint: Pinocchio's joint frame (o_{i-1}, z_{i-1}, x_i); secondary joint:
    frame j (which does not spin, so Pinocchio's turned back by q_j); moments about the
    bearing centre (origin + offset z)."""
    tree.forward(names, q)
    fext = tree.load_fext(extra_f, extra_m)
    for F, fr in zip(mesh_force_world, frames):
        tree.add_point_force(fext, fr["j"], F, fr["p"])
        tree.add_point_force(fext, fr["k"], -F, fr["p"])
    tau = tree.rnea(names, q, v, a, fext)
    prim = set(tree.primary_joints)
    J = len(names)
    jf, jm = np.zeros((J, 3)), np.zeros((J, 3))
    for i, name in enumerate(names):
        f = tree.data.f[tree.joint_id[name]]
        off = ((tree.raw["joints"][name].get("bearing") or {}).get("offset", 0.0))
        fl, ml = f.linear.copy(), f.angular - np.cross([0.0, 0.0, off], f.linear)
        if name not in prim:
            c, s = np.cos(q[i]), np.sin(q[i])
            Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            fl, ml = Rz @ fl, Rz @ ml
        jf[i], jm[i] = fl, ml
    return tau, jf, jm
