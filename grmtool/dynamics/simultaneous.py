"""The simultaneous method (spec section 7): every balance equation of every moving link
in every unknown, solved together per sample, batched. The baseline and cross-check of
the two-step method; it borrows nothing from it (no step-1 matrix, no solve order, no
subtree sums).

Per moving link: force balance and moment balance about its centre of mass, world frame
(6 equations). Unknowns: per joint the reaction (fx, fy, fz, mx, my) in its joint frame at
the bearing centre, per actuator its torque (the axial reaction moment of its joint), per
gear pair its tangential force t. The radial and axial mesh components carry |t|, which
makes the system piecewise linear: it is solved for a guess of the signs of t, the signs
are updated from the solution, and the samples whose signs changed are solved again until
the signs agree with the solution. Samples with no sign-consistent solution are reported.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.mechanism import Mechanism
from .kinematics import LinkMotion, joint_frames
from .loads import end_effector_load, mesh_placement

MAX_SIGN_ITERATIONS = 8
MATRIX_BYTES = 256 * 2**20     # the batched system matrices of one chunk: at most 256 MiB


@dataclass(frozen=True)
class SimultaneousSolution:
    tangential: np.ndarray       # (N, m)
    motor_torque: np.ndarray     # (N, n_act)
    joint_force: np.ndarray      # (N, J, 3) joint frame
    joint_moment: np.ndarray     # (N, J, 3) joint frame; [..., 2] = motor torque or 0
    inconsistent: np.ndarray     # (N,) bool: no sign-consistent solution found
    iterations: int
    reducer_torque: np.ndarray | None = None   # (N, r) output torque of each reducer
    friction: object | None = None  # dynamics.friction.FrictionLoads (the container only)


def _skew(v: np.ndarray) -> np.ndarray:
    S = np.zeros(v.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -v[..., 2], v[..., 1]
    S[..., 1, 0], S[..., 1, 2] = v[..., 2], -v[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -v[..., 1], v[..., 0]
    return S


def _reducer_axes(mech: Mechanism, rot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World directions (N, r, 3) of each reducer's input and output axis, from the
    housing's rotation."""
    red = mech.reducers
    Rh = rot[:, red.housing]
    return (np.einsum("nrij,rj->nri", Rh, red.axis_in_in_housing),
            np.einsum("nrij,rj->nri", Rh, red.axis_out_in_housing))


def _assemble(mech: Mechanism, com, jrot, jcentre, mframes, mpoints, sign, raxes=None):
    """System matrix (N, 6(L-1), 6J) for the given signs of t (N, m)."""
    N = com.shape[0]
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    M = np.zeros((N, 6 * J, 6 * J))
    col_xi, col_t = 5 * J, 5 * J + na
    act_of = {int(j): a for a, j in enumerate(mech.actuator_joint)}

    def put(link: int, col: slice | int, force_cols: np.ndarray, moment_cols: np.ndarray):
        if link == 0:
            return
        r = 6 * (link - 1)
        M[:, r:r + 3, col] += force_cols
        M[:, r + 3:r + 6, col] += moment_cols

    for j in range(J):
        child, par = j + 1, int(mech.parent[j + 1])
        R = jrot[:, j]
        for link, s in ((child, 1.0), (par, -1.0)):
            if link == 0:
                continue
            lever = _skew(jcentre[:, j] - com[:, link]) @ R
            put(link, slice(5 * j, 5 * j + 3), s * R, s * lever)
            put(link, slice(5 * j + 3, 5 * j + 5), np.zeros((N, 3, 2)), s * R[:, :, :2])
            if j in act_of:
                put(link, col_xi + act_of[j], np.zeros((N, 3)), s * R[:, :, 2])
    gs = mech.gears
    for u in range(m):
        X, Y, Z = mframes[:, u, :, 0], mframes[:, u, :, 1], mframes[:, u, :, 2]
        d = Y + sign[:, u, None] * (gs.radial_coef[u] * X + gs.axial_coef[u] * Z)
        for link, s in ((gs.link_j[u], 1.0), (gs.link_k[u], -1.0)):
            put(int(link), col_t + u, s * d, s * np.cross(mpoints[:, u] - com[:, link], d))
    red = mech.reducers
    for r in range(red.count):
        # unknown: the output torque tau about u_out; the ideal reducer's power
        # tau (w_out - w_h).u_out + T_in (w_in - w_h).u_in vanishes with w_in - w_h = N (w_out - w_h)
        # in the senses of the axes, so T_in = -tau / N; the housing takes the rest
        u_in, u_out = raxes[0][:, r], raxes[1][:, r]
        t_in = -u_in / red.ratio[r]
        zero = np.zeros((N, 3))
        col = col_t + m + r
        put(int(red.link_out[r]), col, zero, u_out)
        put(int(red.link_in[r]), col, zero, t_in)
        put(int(red.housing[r]), col, zero, -(u_out + t_in))
    return M


def balance_rhs(mech: Mechanism, motion: LinkMotion, f_star: np.ndarray, n_star: np.ndarray,
                load_force: np.ndarray | None = None,
                load_moment: np.ndarray | None = None) -> np.ndarray:
    """(N, 6 (L-1)) right-hand sides: per moving link its inertia force and moment about
    its centre of mass, less the end-effector load (world frame)."""
    N, J = f_star.shape[0], mech.n_joints
    f_l, p_l, m_l = end_effector_load(mech, motion, load_force, load_moment)
    ee = mech.end_effector
    rhs_f = np.array(f_star[:, 1:])
    rhs_m = np.array(n_star[:, 1:])
    rhs_f[:, ee - 1] -= f_l
    rhs_m[:, ee - 1] -= np.cross(p_l - motion.com[:, ee], f_l) + m_l
    return np.concatenate([rhs_f, rhs_m], axis=2).reshape(N, 6 * J)


def simultaneous(mech: Mechanism, motion: LinkMotion, f_star: np.ndarray, n_star: np.ndarray,
                 load_force: np.ndarray | None = None, load_moment: np.ndarray | None = None,
                 chunk: int | None = None,
                 applied_moments: np.ndarray | None = None) -> SimultaneousSolution:
    """Solve all balance equations together, per sample (batched, in chunks).
    ``applied_moments``: known extra moments (N, L-1, 3) on the moving links (world)."""
    if mech.has_friction and applied_moments is None:     # friction hook (section 10)
        return _with_friction(mech, motion, f_star, n_star, load_force, load_moment, chunk)
    N = f_star.shape[0]
    J, m, na = mech.n_joints, mech.gears.count, mech.n_actuators
    if chunk is None:                 # bounded memory whatever the mechanism's size
        chunk = max(1, MATRIX_BYTES // (8 * (6 * J) ** 2))
    rhs = balance_rhs(mech, motion, f_star, n_star, load_force, load_moment)
    if applied_moments is not None:
        rhs = rhs.reshape(N, J, 6).copy()
        rhs[:, :, 3:] -= applied_moments
        rhs = rhs.reshape(N, 6 * J)
    jrot, jcentre = joint_frames(mech, motion)
    if m:
        mframes, mpoints = mesh_placement(mech, motion)
    else:
        mframes, mpoints = np.zeros((N, 0, 3, 3)), np.zeros((N, 0, 3))
    x = np.zeros((N, 6 * J))
    inconsistent = np.zeros(N, dtype=bool)
    iterations = 0
    for start in range(0, N, chunk):
        sl = slice(start, min(N, start + chunk))
        n_c = sl.stop - sl.start
        sign = np.ones((n_c, m))
        todo = np.arange(n_c)
        for it in range(MAX_SIGN_ITERATIONS):
            iterations = max(iterations, it + 1)
            idx = todo + sl.start
            raxes = _reducer_axes(mech, motion.rot[idx])
            M = _assemble(mech, motion.com[idx], jrot[idx], jcentre[idx], mframes[idx],
                          mpoints[idx], sign[todo], raxes)
            sol = np.linalg.solve(M, rhs[idx][..., None])[..., 0]
            x[idx] = sol
            t = sol[:, 5 * J + na:5 * J + na + m]
            if m == 0:              # no gear pairs: the system is linear, one solve
                todo = todo[:0]
                break
            scale = np.maximum(np.abs(t).max(axis=1, keepdims=True), 1e-300)
            new = np.where(np.abs(t) <= 1e-12 * scale, sign[todo], np.sign(t))
            changed = np.any(new != sign[todo], axis=1)
            sign[todo] = new
            todo = todo[changed]
            if todo.size == 0:
                break
        inconsistent[todo + sl.start] = True
    reac = x[:, :5 * J].reshape(N, J, 5)
    xi = x[:, 5 * J:5 * J + na]
    t = x[:, 5 * J + na:5 * J + na + m]
    moment = np.zeros((N, J, 3))
    moment[:, :, :2] = reac[:, :, 3:]
    moment[:, mech.actuator_joint, 2] = xi
    return SimultaneousSolution(t, xi, reac[:, :, :3], moment, inconsistent, iterations,
                                x[:, 5 * J + na + m:])


# ---- friction (docs/theory.md section 10), from the balance equations' own unknowns ----
FRICTION_TOLERANCE = 1e-12
FRICTION_MAX_ITERATIONS = 60


def _friction_terms(mech: Mechanism, motion: LinkMotion, sol: SimultaneousSolution, jrot,
                    mframes):
    """Friction moments on every moving link (N, L-1, 3), world, for the solution ``sol``
    (the law written out in the world frame), and the loss powers."""
    from .friction import FrictionLoads
    fm, gs = mech.friction, mech.gears
    N, J, m = sol.tangential.shape[0], mech.n_joints, gs.count
    L = mech.n_links
    t = sol.tangential
    ext = np.zeros((N, L, 3))
    # meshes: the contact force f on j's gear moved by s along the pitch tangent y adds the
    # couple s y x f on j's gear and its opposite on k's; per unit s|t| that is w
    c = np.zeros((N, m))
    mesh_loss = np.zeros((N, m))
    mesh_input = np.zeros((N, m))
    for u in range(m):
        X, Y, Z = mframes[:, u, :, 0], mframes[:, u, :, 1], mframes[:, u, :, 2]
        f_unit = gs.radial_coef[u] * X + gs.axial_coef[u] * Z     # the |t| part of f / |t|
        w = np.cross(Y, f_unit)                                   # y x (y sign t) = 0
        Rc = motion.rot[:, gs.carrier[u]]
        u_k = Rc @ gs.axis_k_in_carrier[u]
        j, k, cr = gs.link_j[u], gs.link_k[u], gs.carrier[u]
        w_rel_j = np.einsum("ni,ni->n", motion.omega[:, j] - motion.omega[:, cr], Z)
        eta = fm.mesh_efficiency[u]
        if eta < 1.0:
            a = np.einsum("ni,ni->n", w, Z)
            b = gs.ratio[u] * np.einsum("ni,ni->n", w, u_k)
            # power into j at the pitch point r_j t w_rel_j; k drives j when it is > 0:
            # j gets eta times what k gives: r_j t + c a = eta (r_j t + c b)  (per w_rel_j)
            c_k_drives = -(1 - eta) * gs.radius_j[u] * t[:, u] / (a - eta * b)
            # j drives k: k gets eta times what j gives: -(r_j t + c b) = -eta (r_j t + c a)
            c_j_drives = (1 - eta) * gs.radius_j[u] * t[:, u] / (eta * a - b)
            sig = np.sign(t[:, u]) * np.tanh(w_rel_j / fm.speed_scale)
            # the regularised blend: c_k_drives at sigma = 1, c_j_drives at -1, 0 at 0
            c[:, u] = sig * (0.5 * (1 + sig) * c_k_drives - 0.5 * (1 - sig) * c_j_drives)
        cw = c[:, u, None] * w
        ext[:, j] += cw
        ext[:, k] -= cw
        mesh_loss[:, u] = -np.einsum("ni,ni->n", cw, motion.omega[:, j] - motion.omega[:, k])
        pitch = gs.radius_j[u] * t[:, u] * w_rel_j                  # into j at the pitch point
        into_j = pitch + np.einsum("ni,ni->n", cw, motion.omega[:, j] - motion.omega[:, cr])
        into_k = -pitch - np.einsum("ni,ni->n", cw, motion.omega[:, k] - motion.omega[:, cr])
        mesh_input[:, u] = np.maximum(np.abs(into_j), np.abs(into_k))
    # joints: bearings (load from the reactions) and rotors, axial, parent on child
    rate = motion.joint_rate
    f = sol.joint_force
    tilt = np.hypot(sol.joint_moment[:, :, 0], sol.joint_moment[:, :, 1])
    load = np.hypot(f[..., 0], f[..., 1]) + np.abs(f[..., 2]) + 2 * tilt / fm.bearing_diameter
    bearing = -(fm.bearing_mu * load * fm.bearing_diameter / 2 + fm.bearing_drag) \
        * np.tanh(rate / fm.speed_scale)
    ra = rate[:, mech.actuator_joint]
    rotor = -(fm.rotor_viscous * ra + fm.rotor_coulomb * np.tanh(ra / fm.speed_scale))
    axial = np.array(bearing)
    axial[:, mech.actuator_joint] += rotor
    for jj in range(J):
        mo = axial[:, jj, None] * jrot[:, jj, :, 2]
        ext[:, jj + 1] += mo
        ext[:, mech.parent[jj + 1]] -= mo
    red_parts = {}
    red = mech.reducers
    if fm.has_reducer_loss:
        # reducers: the loss as a couple c u_in on the input, its opposite on the housing.
        # Input drives (tau w_out > 0): the input's torque on the reducer is tau/(N eta), so
        # the reducer's torque on the input is -tau/N + c = -tau/(N eta); back-driven it is
        # -eta tau/N; blended by the regularised sign of the power tau w_out
        tau = sol.reducer_torque
        Rh = motion.rot[:, red.housing]
        u_in = np.einsum("nrij,rj->nri", Rh, red.axis_in_in_housing)
        u_out = np.einsum("nrij,rj->nri", Rh, red.axis_out_in_housing)
        w_h = motion.omega[:, red.housing]
        w_in = np.einsum("nri,nri->nr", motion.omega[:, red.link_in] - w_h, u_in)
        w_out = np.einsum("nri,nri->nr", motion.omega[:, red.link_out] - w_h, u_out)
        eta = fm.reducer_efficiency
        c_in_drives = -(1 - eta) * tau / (red.ratio * eta)
        c_back = (1 - eta) * tau / red.ratio
        sig = np.sign(tau) * np.tanh(w_out / fm.speed_scale)
        c_red = sig * (0.5 * (1 + sig) * c_in_drives - 0.5 * (1 - sig) * c_back)
        for r in range(red.count):
            cu = c_red[:, r, None] * u_in[:, r]
            ext[:, red.link_in[r]] += cu
            ext[:, red.housing[r]] -= cu
        p_in = (tau / red.ratio - c_red) * w_in
        red_parts = {"reducer_couple": c_red, "reducer_loss": p_in - tau * w_out,
                     "reducer_input": np.maximum(np.abs(p_in), np.abs(tau * w_out))}
    loads = FrictionLoads(c, mesh_loss, bearing, -bearing * rate, rotor, -rotor * ra, 0, 0.0,
                          mesh_input, **red_parts)
    return ext[:, 1:], loads


def _with_friction(mech, motion, f_star, n_star, load_force, load_moment, chunk):
    """The fixed point of the whole system with the friction moments as known applied
    moments, from the frictionless solution."""
    from dataclasses import replace
    N = f_star.shape[0]
    jrot, _ = joint_frames(mech, motion)
    mframes = (mesh_placement(mech, motion)[0] if mech.gears.count
               else np.zeros((N, 0, 3, 3)))
    args = (motion, f_star, n_star, load_force, load_moment, chunk)
    sol = simultaneous(mech, *args, applied_moments=np.zeros((N, mech.n_joints, 3)))
    change, it = np.inf, 0
    for it in range(1, FRICTION_MAX_ITERATIONS + 1):
        ext, loads = _friction_terms(mech, motion, sol, jrot, mframes)
        new = simultaneous(mech, *args, applied_moments=ext)
        change = 0.0
        for a, b in ((sol.motor_torque, new.motor_torque), (sol.tangential, new.tangential),
                     (sol.reducer_torque, new.reducer_torque)):
            if a is not None and a.size:
                change = max(change, float(np.abs(b - a).max() / max(np.abs(b).max(), 1e-300)))
        sol = new
        if change <= FRICTION_TOLERANCE:
            break
    else:
        import warnings
        warnings.warn(f"friction: the simultaneous fixed point did not converge in"
                      f" {FRICTION_MAX_ITERATIONS} iterations (last relative change {change:.3g})",
                      RuntimeWarning, stacklevel=3)
    return replace(sol, friction=replace(loads, iterations=it, change=change))
