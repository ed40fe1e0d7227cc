"""The two-step inverse dynamics (spec section 6; paper sections 5-6).

Step 1 solves only the tangential mesh forces and the motor torques from one axial
moment balance per joint, block by block in the model's solve order; the matrix is the
constant ``mech.step1_matrix`` (its block inverses were computed at compile time), so per
sample only the right-hand side is formed. Step 2 gives every joint reaction from the
subtree sums of (inertia wrench - applied wrench), leaves first; the axial component of
each reaction moment is the step-2 residual of the axial balance used in step 1.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..model.mechanism import Mechanism
from .kinematics import LinkMotion, joint_axes, joint_frames
from .loads import end_effector_load, mesh_force_local, mesh_placement
from . import reducers as _reducers


@dataclass(frozen=True)
class Loads:
    """Solution of an inverse-dynamics method, shapes (N, ...).

    tangential: (N, m) t of each pair (force of k on j along the mesh y, N).
    mesh_force: (N, m, 3) the force of k's gear on j's gear in the mesh frame.
    motor_torque: (N, n_act) N m.
    joint_force, joint_moment: (N, J, 3) the parent's force on the child and its moment
    about the bearing centre, in the joint frame; joint_moment[..., 2] is the axial part
    (the motor torque at an actuated joint, else ~0).
    """

    tangential: np.ndarray
    mesh_force: np.ndarray
    motor_torque: np.ndarray
    joint_force: np.ndarray
    joint_moment: np.ndarray
    reducer_torque: np.ndarray | None = None   # (N, r) output torque of each reducer, N m
    friction: object | None = None    # dynamics.friction.FrictionLoads when the model has friction


def subtree_sum(parent: np.ndarray, per_link: np.ndarray) -> np.ndarray:
    """(N, L, ...) -> (N, L, ...): each link's value plus those of all links below it."""
    out = np.array(per_link)
    for i in range(len(parent) - 1, 0, -1):
        out[:, parent[i]] += out[:, i]
    return out


def applied_wrench_about_origin(mech, motion, f_star, n_star, load_force=None, load_moment=None):
    """Per link (N, L, 3) x2: inertia wrench minus the end-effector load, about the world
    origin (the part of each link's balance that does not involve joints or meshes)."""
    force = np.array(f_star)
    moment = n_star + np.cross(motion.com, f_star)
    f_l, p_l, m_l = end_effector_load(mech, motion, load_force, load_moment)
    ee = mech.end_effector
    force[:, ee] -= f_l
    moment[:, ee] -= np.cross(p_l, f_l) + m_l
    return force, moment


def step1_rhs(mech: Mechanism, motion: LinkMotion, force0: np.ndarray,
              moment0: np.ndarray) -> np.ndarray:
    """(N, J): moment about each joint's axis of the subtree's inertia-minus-load wrench."""
    f_sub = subtree_sum(mech.parent, force0)[:, 1:]
    m_sub = subtree_sum(mech.parent, moment0)[:, 1:]
    axis, point = joint_axes(mech, motion)
    return np.einsum("nji,nji->nj", axis, m_sub - np.cross(point, f_sub))


def solve_step1(mech: Mechanism, rhs: np.ndarray) -> np.ndarray:
    """Unknowns (N, m + n_act) = [t..., ξ...], block by block in the solve order."""
    x = np.zeros((rhs.shape[0], mech.step1_matrix.shape[1]))
    for block in mech.step1_blocks:
        b = rhs[:, block.equations]
        if block.known:
            b = b - x[:, block.known] @ block.coupling.T
        x[:, block.unknowns] = b @ block.inverse.T
    return x


def reactions(mech: Mechanism, motion: LinkMotion, force0: np.ndarray, moment0: np.ndarray,
              tangential: np.ndarray, motor_torque: np.ndarray,
              reducer_torque: np.ndarray | None = None):
    """Step 2: joint reactions (N, J, 3) x2 in the joint frames, and mesh forces."""
    gs = mech.gears
    local = mesh_force_local(mech, tangential)
    force = np.array(force0)
    moment = np.array(moment0)
    if gs.count:
        frames, points = mesh_placement(mech, motion)
        g = np.einsum("nmij,nmj->nmi", frames, local)        # on j's gear, world
        pm = np.cross(points, g)
        for u in range(gs.count):
            j, k = gs.link_j[u], gs.link_k[u]
            force[:, j] -= g[:, u]
            moment[:, j] -= pm[:, u]
            force[:, k] += g[:, u]
            moment[:, k] += pm[:, u]
    if reducer_torque is not None:                       # reducers: torques, no force
        _reducers.apply_torques(mech, motion, moment, reducer_torque)
    f_sub = subtree_sum(mech.parent, force)[:, 1:]
    m_sub = subtree_sum(mech.parent, moment)[:, 1:]
    rot, centre = joint_frames(mech, motion)
    n_centre = m_sub - np.cross(centre, f_sub)
    f_local = np.einsum("njik,nji->njk", rot, f_sub)
    n_local = np.einsum("njik,nji->njk", rot, n_centre)
    return f_local, n_local, local


def two_step(mech: Mechanism, motion: LinkMotion, f_star: np.ndarray, n_star: np.ndarray,
             load_force: np.ndarray | None = None, load_moment: np.ndarray | None = None) -> Loads:
    """Both steps over all samples. f_star, n_star: (N, L, 3) inertia wrenches (world)."""
    m = mech.gears.count
    force0, moment0 = applied_wrench_about_origin(mech, motion, f_star, n_star, load_force,
                                                  load_moment)
    if mech.has_friction:               # friction hook: the fixed point of both steps
        t, xi, f_local, n_local, mesh_local, fr, tau = two_step_with_friction(
            mech, motion, force0, moment0)
        return Loads(t, mesh_local, xi, f_local, n_local, reducer_torque=tau, friction=fr)
    x = solve_step1(mech, step1_rhs(mech, motion, force0, moment0))
    t, xi = x[:, :m], x[:, m:m + mech.n_actuators]
    tau = _reducers.output_torque(mech, x)
    f_local, n_local, mesh_local = reactions(mech, motion, force0, moment0, t, xi, tau)
    return Loads(t, mesh_local, xi, f_local, n_local, tau)


def two_step_with_friction(mech, motion, force0, moment0):
    """The fixed point of the two steps with friction. Returns (t, xi, f_local, n_local,
    mesh_local, FrictionLoads)."""
    from .friction import (MAX_ITERATIONS, REFERENCE_TOLERANCE, TOLERANCE, _relative_change,
                           friction_moments, joint_friction, losses, mesh_couple, reducer_couple)
    fm, gs = mech.friction, mech.gears
    m = gs.count
    N = force0.shape[0]
    rate = motion.joint_rate
    omega_jc = rate @ gs.rotation_j.T
    if m:
        frames, points = mesh_placement(mech, motion)
        w_world = np.einsum("nmij,mj->nmi", frames, fm.couple_dir)
    else:
        frames, points, w_world = np.zeros((N, 0, 3, 3)), np.zeros((N, 0, 3)), np.zeros((N, 0, 3))
    axis, _ = joint_axes(mech, motion)
    rot, centre = joint_frames(mech, motion)
    rhs0 = step1_rhs(mech, motion, force0, moment0)
    lossy_reducers = fm.has_reducer_loss       # reducers: a loss couple on the input
    if lossy_reducers:
        omega_out = rate @ mech.reducers.rotation_out.T
        axis_in_world = _reducers.torques_world(mech, motion)[1] * -mech.reducers.ratio[:, None]
    c_red = None

    def reactions(x, moment):
        """Step 2 with the placements computed once (as two_step.reactions)."""
        t = x[:, :m]
        local = mesh_force_local(mech, t)
        force, mom = np.array(force0), np.array(moment)
        tau = _reducers.output_torque(mech, x)
        if tau is not None:                              # reducers: torques, no force
            _reducers.apply_torques(mech, motion, mom, tau)
        if m:
            g = np.einsum("nmij,nmj->nmi", frames, local)
            pm = np.cross(points, g)
            for u in range(m):
                j, k = gs.link_j[u], gs.link_k[u]
                force[:, j] -= g[:, u]
                mom[:, j] -= pm[:, u]
                force[:, k] += g[:, u]
                mom[:, k] += pm[:, u]
        f_sub = subtree_sum(mech.parent, force)[:, 1:]
        m_sub = subtree_sum(mech.parent, mom)[:, 1:]
        n_centre = m_sub - np.cross(centre, f_sub)
        return (np.einsum("njik,nji->njk", rot, f_sub),
                np.einsum("njik,nji->njk", rot, n_centre), local)

    x = solve_step1(mech, rhs0)
    f_loc, n_loc, mesh_local = reactions(x, moment0)
    change, previous, it = np.inf, np.inf, 0
    for it in range(1, MAX_ITERATIONS + 1):
        t_used = x[:, :m]
        c = mesh_couple(fm, gs.radius_j, t_used, omega_jc)
        bearing, rotor = joint_friction(fm, mech.actuator_joint, rate, f_loc, n_loc)
        if lossy_reducers:
            tau_used = _reducers.output_torque(mech, x)
            c_red = reducer_couple(fm, mech.reducers.ratio, tau_used, omega_out)
        ext = friction_moments(mech, motion, c, bearing, rotor, w_world, axis,
                               c_red, axis_in_world if lossy_reducers else None)
        # step 1: the friction moments are known moments on each subtree (pure couples:
        # their moment about any point of the axis is the same)
        rhs = rhs0 - np.einsum("nji,nji->nj", axis, subtree_sum(mech.parent, ext)[:, 1:])
        x_new = solve_step1(mech, rhs)
        f_loc, n_loc, mesh_local = reactions(x_new, moment0 - ext)
        change = _relative_change(x, x_new, m)
        x = x_new
        # on to REFERENCE_TOLERANCE, or until the change stops falling once within
        # TOLERANCE (round-off): the reference must be nearer the fixed point than the
        # kernels it checks (a slowly contracting random mechanism stopped at 1e-12 was
        # 6.2e-12 of its peak mesh couple from it, the kernels 1.3e-12 when it goes on)
        if change <= REFERENCE_TOLERANCE or (change <= TOLERANCE and change >= previous):
            break
        previous = change
    if not change <= TOLERANCE:
        warnings.warn(f"friction: the two-step fixed point did not converge in {MAX_ITERATIONS}"
                      f" iterations (last relative change {change:.3g}, tolerance {TOLERANCE:g})",
                      RuntimeWarning, stacklevel=2)
    loads = losses(mech, fm, omega_jc, rate, c, bearing, rotor, it, change, t_used,
                   c_red, tau_used if lossy_reducers else None)
    return (x[:, :m], x[:, m:m + mech.n_actuators], f_loc, n_loc, mesh_local, loads,
            _reducers.output_torque(mech, x))
