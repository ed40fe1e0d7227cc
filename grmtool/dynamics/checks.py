"""Self-checks computed per sample: energies and the power balance (spec section 9).

power_residual = Σ motor power + load power - d(T + V)/dt, with d(T + V)/dt evaluated
analytically as Σ (v_com · F* + ω · N*) (F* includes -m g, so v·F* carries dV/dt; and
d/dt ½ ωᵀIω = ω · (I ω̇ + ω × I ω) since ω · (ω × Iω) = 0).
"""
from __future__ import annotations

import numpy as np

from ..model.mechanism import Mechanism
from .kinematics import LinkMotion
from .loads import end_effector_load


def kinetic_energy(mech: Mechanism, motion: LinkMotion) -> np.ndarray:
    """T (N,) in J."""
    I_world = np.einsum("nlij,ljk,nlmk->nlim", motion.rot, mech.inertia_in_link, motion.rot)
    rot_part = 0.5 * np.einsum("nli,nlij,nlj->n", motion.omega, I_world, motion.omega)
    return rot_part + 0.5 * np.einsum("l,nli,nli->n", mech.mass, motion.v_com, motion.v_com)


def potential_energy(mech: Mechanism, motion: LinkMotion) -> np.ndarray:
    """V (N,) in J, zero at the base origin: -Σ m g · com over the moving links (link 0,
    the fixed base, adds only a constant that the power balance never sees; the compiled
    kernels leave it out too)."""
    return -np.einsum("l,nli,i->n", mech.mass[1:], motion.com[:, 1:], mech.gravity)


def load_power(mech: Mechanism, motion: LinkMotion, load_force=None, load_moment=None) -> np.ndarray:
    """Power (N,) W delivered by the environment's load to the end effector."""
    f, p, mo = end_effector_load(mech, motion, load_force, load_moment)
    ee = mech.end_effector
    v_p = motion.v_origin[:, ee] + np.cross(motion.omega[:, ee], p - motion.origin[:, ee])
    return np.einsum("ni,ni->n", f, v_p) + np.einsum("ni,ni->n", mo, motion.omega[:, ee])


def energy_rate(motion: LinkMotion, f_star: np.ndarray, n_star: np.ndarray) -> np.ndarray:
    """d(T + V)/dt (N,) W."""
    return (np.einsum("nli,nli->n", motion.v_com, f_star)
            + np.einsum("nli,nli->n", motion.omega, n_star))


def power_residual(motor_power: np.ndarray, p_load: np.ndarray, de_dt: np.ndarray) -> np.ndarray:
    """(N,) W: Σ motor power + load power - d(T+V)/dt."""
    return motor_power.sum(axis=1) + p_load - de_dt
