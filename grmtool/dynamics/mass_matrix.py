"""The exact reduced mass matrix and bias forces of a geared mechanism (docs/theory.md
section 9), batched over samples.

The mechanism is its spanning tree (every link, primary and secondary, on its own
revolute joint) with the gear constraints ``q̇_all = G θ̇``, ``G = [I; B]`` constant. So
with ``H(θ)`` the tree's joint-space mass matrix and ``τ_tree(θ, θ̇, 0)`` the tree's
inverse dynamics at zero acceleration (Coriolis, centrifugal, gyroscopic, gravity, load)::

    M(θ) = Gᵀ H(θ) G        h(θ, θ̇) = Gᵀ τ_tree(θ, G θ̇, 0)        (no Ġ term: G is constant)

and the motor torques ξ satisfy ``A ξ = M θ̈ + h`` (``A = G[actuated]ᵀ``). In actuator
coordinates (actuated joint angles ``Q = Aᵀ θ``): ``M_Q = A⁻¹ M A⁻ᵀ``, ``h_Q = A⁻¹ h``.

- ``H`` is formed by the composite-rigid-body algorithm on the tree in the world frame,
  with each composite body kept as (mass, first moment about the world origin, inertia
  about the world origin): one leaves-up pass of sums, then one 6-vector product per
  ancestor pair of joints. Each body's inertia is the model's own (``R I_link Rᵀ`` with
  the link frame of :mod:`kinematics`, so a secondary link's non-spinning frame; it is
  axisymmetric about its spin axis, the same model the two-step method uses).
- ``τ_tree`` is the two-step method's own right-hand side: the moment about each joint's
  axis of the subtree's inertia-minus-load wrench (:func:`two_step.step1_rhs`), from
  :func:`kinematics.link_motion` with ``θ̈ = 0``.

Nothing here is a finite difference; both are exact to round-off. Both also have a
compiled engine (numba, :mod:`mass_matrix_kernel`: the same formulas, one pass per
sample); ``engine="auto"`` takes it only for calls of :data:`COMPILED_MIN_SAMPLES` or
more (its first compile costs seconds once per machine; below, the numpy reference is
as fast as that and imports no numba); ``grmtool simulate``, which evaluates one state
thousands of times, asks for it by name.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Literal

import numpy as np

from ..model.mechanism import Mechanism
from .kinematics import inertia_wrenches, link_motion
from .two_step import applied_wrench_about_origin, step1_rhs

Coordinates = Literal["joints", "actuators"]

#: "auto" runs the compiled kernels from this many samples in one call
COMPILED_MIN_SAMPLES = 20_000


def _compiled(engine: str, samples: int) -> bool:
    """Whether the compiled kernel runs (``engine`` checked by the caller)."""
    from .fast import HAVE_NUMBA
    return engine == "compiled" or (engine == "auto" and HAVE_NUMBA
                                    and samples >= COMPILED_MIN_SAMPLES)


def _as_states(mech: Mechanism, x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    n = mech.n_primary
    if a.ndim == 1:
        a = a.reshape(1, n) if a.shape[0] == n else a.reshape(-1, 1)
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(f"{name} must have shape (N, {n}), got {np.shape(x)}")
    return a


def _tree_tables(mech: Mechanism):
    """Per joint j (child link j+1): the joints on the path from the base to it (its
    ancestors and itself), and each link's joint chain."""
    J = mech.n_joints
    parent = mech.parent
    ancestors = []
    for j in range(J):
        path = []
        link = j + 1
        while link > 0:
            path.append(link - 1)
            link = parent[link]
        ancestors.append(tuple(sorted(path)))
    return tuple(ancestors)


def link_placement(mech: Mechanism, theta: np.ndarray) -> tuple[list, list]:
    """World rotation and origin of every link frame: the position part of
    :func:`kinematics.link_motion`, the same formulas without the rates, laid out
    component-first for speed: per link a (3, 3, N) rotation and a (3, N) origin."""
    N = theta.shape[0]
    L, n = mech.n_links, mech.n_primary
    rot = [np.broadcast_to(np.eye(3)[:, :, None], (3, 3, N))]
    origin = [np.zeros((3, N))]
    for i in range(1, L):
        p = mech.parent[i]
        Rp = rot[p]
        if i <= n:
            ang = mech.theta_offset[i] + theta[:, i - 1]
            c, s = np.cos(ang), np.sin(ang)
            Ra = mech.rot_x_alpha[i]
            # Rz(ang) @ Rx(alpha): rows c*r0 - s*r1, s*r0 + c*r1, r2
            local = np.empty((3, 3, N))
            local[0] = Ra[0][:, None] * c - Ra[1][:, None] * s
            local[1] = Ra[0][:, None] * s + Ra[1][:, None] * c
            local[2] = Ra[2][:, None]
            R = np.einsum("ikn,kjn->ijn", Rp, local)
            arm = np.einsum("ijn,j->in", R, mech.p_in_child[i])
        else:
            R = np.einsum("ikn,kj->ijn", Rp, mech.fixed_rot[i])
            arm = np.einsum("ijn,j->in", Rp, mech.fixed_origin[i])
        rot.append(R)
        origin.append(origin[p] + arm)
    return rot, origin


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for component-first (3, N) arrays."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _tree_mass_matrix_cf(mech: Mechanism, theta: np.ndarray) -> np.ndarray:
    """H as (J, J, N) (component-first; see :func:`tree_mass_matrix`)."""
    N = theta.shape[0]
    L, J, n = mech.n_links, mech.n_joints, mech.n_primary
    rot, origin = link_placement(mech, theta)
    # per body: mass m, first moment h = m c, inertia about the world origin
    # I_O = R I_c Rᵀ + m (|c|² 1 - c cᵀ)
    m_c = np.array(mech.mass, dtype=float)
    h, I_O = [], []
    for i in range(L):
        R, mi = rot[i], mech.mass[i]
        com = origin[i] + np.einsum("ijn,j->in", R, mech.com_in_link[i])
        RI = np.einsum("ijn,jk->ikn", R, mech.inertia_in_link[i])
        Ii = np.einsum("ikn,lkn->iln", RI, R)
        Ii -= mi * (com[:, None] * com[None, :])
        tr = mi * (com * com).sum(axis=0)
        for k in range(3):
            Ii[k, k] += tr
        h.append(mi * com)
        I_O.append(Ii)
    # composite bodies, leaves up (parent[i] < i)
    for i in range(L - 1, 0, -1):
        p = mech.parent[i]
        m_c[p] += m_c[i]
        h[p] = h[p] + h[i]
        I_O[p] = I_O[p] + I_O[i]
    # joint motion subspaces (Plücker, world origin): ω = z, v_O = p × z; primary joint
    # i turns about z_{i-1} through o_{i-1}, a secondary joint about its own frame's z
    z, v = [], []
    for j in range(J):
        frame = mech.parent[j + 1] if j < n else j + 1
        zj = rot[frame][:, 2]
        z.append(zj)
        v.append(_cross(origin[frame], zj))
    H = np.zeros((J, J, N))
    for j, path in enumerate(_tree_tables(mech)):
        c = j + 1                                  # child link of joint j
        # spatial momentum of composite c moving with joint j's unit motion
        ang = np.einsum("ijn,jn->in", I_O[c], z[j]) + _cross(h[c], v[j])
        lin = m_c[c] * v[j] + _cross(z[j], h[c])
        for k in path:
            H[k, j] = H[j, k] = (z[k] * ang).sum(axis=0) + (v[k] * lin).sum(axis=0)
    return H


def tree_mass_matrix(mech: Mechanism, theta: np.ndarray) -> np.ndarray:
    """H (N, J, J): the spanning tree's joint-space mass matrix at tree angles G θ
    (composite-rigid-body algorithm, world frame, about the world origin)."""
    theta = _as_states(mech, theta, "theta")
    return np.ascontiguousarray(_tree_mass_matrix_cf(mech, theta).transpose(2, 0, 1))


def _to_actuators(mech: Mechanism, M: np.ndarray | None, h: np.ndarray | None):
    A_inv = np.linalg.inv(mech.A)
    out_M = None
    if M is not None:
        out_M = np.einsum("ai,nij,bj->nab", A_inv, M, A_inv)
        out_M = 0.5 * (out_M + out_M.transpose(0, 2, 1))
    out_h = None if h is None else h @ A_inv.T
    return out_M, out_h


def mass_matrix(mech: Mechanism, theta, coordinates: Coordinates = "joints", *,
                engine: Literal["auto", "compiled", "numpy"] = "auto") -> np.ndarray:
    """The exact reduced mass matrix, (N, n, n), symmetric, positive definite whenever
    every primary motion moves some inertia (a massless link chain gives a singular M).

    ``coordinates="joints"``: in primary joint coordinates θ (``½ θ̇ᵀ M θ̇`` is the kinetic
    energy of every link, gears and rotors included). ``"actuators"``: in actuated joint
    angles ``Q = Aᵀ θ`` (``M_Q = A⁻¹ M A⁻ᵀ``; its diagonal is the inertia each motor
    sees with the others held). theta: (N, n) rad, or (n,) for one sample.
    engine: "compiled" (numba, one pass per sample), "numpy" (the reference, batched
    array code) or "auto" (compiled when numba is installed).
    """
    theta = _as_states(mech, theta, "theta")
    if engine not in ("auto", "compiled", "numpy"):
        raise ValueError(f"engine must be 'auto', 'compiled' or 'numpy', got {engine!r}")
    if _compiled(engine, theta.shape[0]):
        from .mass_matrix_kernel import mass_matrix_compiled
        M = mass_matrix_compiled(mech, theta, _tree_tables(mech))
    else:
        H = _tree_mass_matrix_cf(mech, theta)
        G = mech.G
        M = np.einsum("ja,jkn,kb->nab", G, H, G, optimize=True)
        M = 0.5 * (M + M.transpose(0, 2, 1))      # exactly symmetric (round-off of the sum order)
    if coordinates == "actuators":
        M, _ = _to_actuators(mech, M, None)
    elif coordinates != "joints":
        raise ValueError(f"coordinates must be 'joints' or 'actuators', got {coordinates!r}")
    return M


def tree_bias(mech: Mechanism, theta, theta_d, *, gravity: bool = True, load: bool = True,
              load_force=None, load_moment=None,
              engine: Literal["auto", "compiled", "numpy"] = "auto") -> np.ndarray:
    """τ_tree (N, J) at zero acceleration: the tree joint torques of the motion G θ̇ with
    gravity and the end-effector load (the file's constant one plus optional (N, 3)
    ``load_force``/``load_moment``), as in the two-step method's step-1 right-hand side.
    engine "compiled" (numba; constant load only, else numpy), "numpy" (the reference)."""
    theta = _as_states(mech, theta, "theta")
    theta_d = _as_states(mech, theta_d, "theta_d")
    if engine not in ("auto", "compiled", "numpy"):
        raise ValueError(f"engine must be 'auto', 'compiled' or 'numpy', got {engine!r}")
    if _compiled(engine, theta.shape[0]) and load_force is None and load_moment is None:
        from .mass_matrix_kernel import tree_rnea_compiled
        zero = np.zeros(3)
        return tree_rnea_compiled(mech, theta, theta_d, np.zeros_like(theta),
                                  mech.gravity if gravity else zero,
                                  mech.load_force if load else zero,
                                  mech.load_moment if load else zero)
    if not gravity:
        mech = replace(mech, gravity=np.zeros(3))
    if not load:
        mech = replace(mech, load_force=np.zeros(3), load_moment=np.zeros(3))
        load_force = load_moment = None
    motion = link_motion(mech, theta, theta_d, np.zeros_like(theta))
    f_star, n_star = inertia_wrenches(mech, motion)
    force0, moment0 = applied_wrench_about_origin(mech, motion, f_star, n_star, load_force,
                                                  load_moment)
    return step1_rhs(mech, motion, force0, moment0)


def bias_forces(mech: Mechanism, theta, theta_d, coordinates: Coordinates = "joints", *,
                gravity: bool = True, load: bool = True, load_force=None,
                load_moment=None, engine: Literal["auto", "compiled", "numpy"] = "auto"
                ) -> np.ndarray:
    """h(θ, θ̇) (N, n): Coriolis, centrifugal and gyroscopic terms of every link, gears and
    rotors included, plus gravity and the end-effector load (switch off with
    ``gravity=False``/``load=False``), so that ``M θ̈ + h = A ξ`` (joints) or
    ``M_Q Q̈ + h_Q = ξ`` (actuators) with ξ the motor torques."""
    h = tree_bias(mech, theta, theta_d, gravity=gravity, load=load, load_force=load_force,
                  load_moment=load_moment, engine=engine) @ mech.G
    if coordinates == "actuators":
        _, h = _to_actuators(mech, None, h)
    elif coordinates != "joints":
        raise ValueError(f"coordinates must be 'joints' or 'actuators', got {coordinates!r}")
    return h


def forward_dynamics(mech: Mechanism, theta, theta_d, motor_torque, *, gravity: bool = True,
                     load: bool = True, load_force=None, load_moment=None) -> np.ndarray:
    """θ̈ (N, n) from the motor torques ξ (N, n_act): solves ``M θ̈ = A ξ − h``."""
    theta = _as_states(mech, theta, "theta")
    M = mass_matrix(mech, theta)
    h = bias_forces(mech, theta, theta_d, gravity=gravity, load=load, load_force=load_force,
                    load_moment=load_moment)
    xi = np.asarray(motor_torque, dtype=float).reshape(theta.shape[0], mech.n_actuators)
    rhs = xi @ mech.A.T - h
    return np.linalg.solve(M, rhs[..., None])[..., 0]


def kinetic_energy(mech: Mechanism, theta, theta_d) -> np.ndarray:
    """½ θ̇ᵀ M θ̇ (N,) J."""
    theta_d = _as_states(mech, theta_d, "theta_d")
    M = mass_matrix(mech, theta)
    return 0.5 * np.einsum("ni,nij,nj->n", theta_d, M, theta_d)
