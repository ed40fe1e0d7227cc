"""Friction in the two-step method (numpy reference; docs/theory.md section 10).

The laws (per sample, vectorised):

- mesh u: the contact force stays [radial_coef|t|, t, axial_coef|t|] (equal and opposite
  on the two gears) but acts at a point offset along the pitch tangent y, which adds the
  couple ``c w`` on j's gear and ``-c w`` on k's (w = y x f/|t|, constant in the mesh
  frame). With sigma = sign(t) tanh(omega_jc/omega_s) (the direction of the power through
  the mesh, regularised), c = -sigma r_j t (1-eta) [(1+sigma)/(2 D+) + (1-sigma)/(2 D-)];
  at |sigma| = 1 the driven gear receives exactly eta times the driving gear's power.
- joint: the parent's friction moment on the child about the joint axis,
  -(mu P d/2 + drag) tanh(qdot/omega_s), P = F_r + F_a + 2 M_tilt/d from the reactions;
  at an actuated joint also -(b qdot + tau_c tanh(qdot/omega_s)) (the rotor), which the
  motor torque overcomes.
- reducer r: a couple ``c u_in`` on the input and ``-c u_in`` on the housing, with
  sigma = sign(tau) tanh(omega_out/omega_s) (the power tau omega_out through the reducer,
  regularised) and c = -sigma (1-eta) (tau/N) [(1+sigma)/(2 eta) + (1-sigma)/2]: at
  sigma = 1 the input torque is -tau/(N eta), at sigma = -1 it is -eta tau/N; its loss
  power is -c omega_in >= 0.

Friction depends on the loads, so the two steps are iterated (fixed point) until the
step-1 unknowns change by less than ``TOLERANCE`` of their peak (the numpy reference goes
on to ``REFERENCE_TOLERANCE``, see two_step.two_step_with_friction).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOLERANCE = 1e-12
#: the numpy reference iterates on to this relative change (or until the change stops
#: falling once within TOLERANCE): it checks the compiled kernels, which stop each sample
#: at 1e-13 of that sample's own peak, to 1e-12 of each output's peak
REFERENCE_TOLERANCE = 1e-14
MAX_ITERATIONS = 60


@dataclass(frozen=True)
class FrictionLoads:
    """Friction terms of a solution, shapes (N, ...)."""

    mesh_couple: np.ndarray       # (N, m) c: couple c w on j's gear (N m)
    mesh_loss: np.ndarray         # (N, m) W, >= 0
    bearing_torque: np.ndarray    # (N, J) N m, bearing friction moment of parent on child (axial)
    bearing_loss: np.ndarray      # (N, J) W, >= 0
    rotor_torque: np.ndarray      # (N, n_act) N m, rotor friction (part of the motor torque)
    rotor_loss: np.ndarray        # (N, n_act) W, >= 0
    iterations: int
    change: float                 # last relative change of the fixed point
    mesh_input: np.ndarray | None = None   # (N, m) W, power the driving gear gives the mesh
    reducer_couple: np.ndarray | None = None   # (N, r) c: couple c u_in on the input (N m)
    reducer_loss: np.ndarray | None = None     # (N, r) W, >= 0
    reducer_input: np.ndarray | None = None    # (N, r) W, power the driving side gives the reducer

    _ARRAYS = ("mesh_couple", "mesh_loss", "bearing_torque", "bearing_loss", "rotor_torque",
               "rotor_loss", "mesh_input", "reducer_couple", "reducer_loss", "reducer_input")

    def join(self, parts: list["FrictionLoads"]) -> "FrictionLoads":
        """Consecutive chunks joined."""
        from dataclasses import replace
        return replace(self, **{k: np.concatenate([getattr(p, k) for p in parts])
                                for k in self._ARRAYS if getattr(self, k) is not None},
                       iterations=max(p.iterations for p in parts),
                       change=max(p.change for p in parts))

    def take(self, idx) -> "FrictionLoads":
        from dataclasses import replace
        return replace(self, **{k: getattr(self, k)[idx] for k in self._ARRAYS
                                if getattr(self, k) is not None})

    @property
    def power_loss(self) -> np.ndarray:
        out = self.mesh_loss.sum(axis=1) + self.bearing_loss.sum(axis=1) + self.rotor_loss.sum(axis=1)
        if self.reducer_loss is not None and self.reducer_loss.size:
            out = out + self.reducer_loss.sum(axis=1)
        return out


def mesh_sigma(fm, t: np.ndarray, omega_jc: np.ndarray) -> np.ndarray:
    """Regularised direction of the power through each mesh: +1 k drives j, -1 j drives k."""
    return np.sign(t) * np.tanh(omega_jc / fm.speed_scale)


def mesh_couple(fm, radius_j: np.ndarray, t: np.ndarray, omega_jc: np.ndarray) -> np.ndarray:
    """c (N, m), the loss couple's magnitude along w on j's gear."""
    s = mesh_sigma(fm, t, omega_jc)
    eta = fm.mesh_efficiency
    lossy = eta < 1.0
    factor = np.where(lossy, 0.5 * (1 + s) / fm.mesh_d_plus + 0.5 * (1 - s) / fm.mesh_d_minus, 0.0)
    return -s * radius_j * t * (1.0 - eta) * factor


def reducer_couple(fm, ratio: np.ndarray, tau: np.ndarray, omega_out: np.ndarray) -> np.ndarray:
    """c (N, r), each reducer's loss couple on its input about u_in (reaction on the
    housing), from its output torque ``tau`` and output speed rel. housing ``omega_out``."""
    eta = fm.reducer_efficiency
    s = np.sign(tau) * np.tanh(omega_out / fm.speed_scale)
    return -s * (1.0 - eta) * (tau / ratio) * (0.5 * (1 + s) / eta + 0.5 * (1 - s))


def bearing_load(fm, joint_force_local: np.ndarray, joint_moment_local: np.ndarray) -> np.ndarray:
    """P (N, J) = F_r + F_a + 2 M_tilt / d from the joint-frame reactions."""
    f, mo = joint_force_local, joint_moment_local
    return (np.hypot(f[..., 0], f[..., 1]) + np.abs(f[..., 2])
            + 2.0 * np.hypot(mo[..., 0], mo[..., 1]) / fm.bearing_diameter)


def joint_friction(fm, actuator_joint, rate: np.ndarray, joint_force_local, joint_moment_local):
    """Bearing (N, J) and rotor (N, n_act) friction moments of parent on child (axial)."""
    reg = np.tanh(rate / fm.speed_scale)
    size = fm.bearing_mu * bearing_load(fm, joint_force_local, joint_moment_local) \
        * fm.bearing_diameter / 2 + fm.bearing_drag
    bearing = -size * reg
    ra = rate[:, actuator_joint]
    rotor = -(fm.rotor_viscous * ra + fm.rotor_coulomb * reg[:, actuator_joint])
    return bearing, rotor


def friction_moments(mech, motion, couple: np.ndarray, bearing: np.ndarray,
                     rotor: np.ndarray, mesh_dir_world: np.ndarray, axis: np.ndarray,
                     red_couple: np.ndarray | None = None, red_axis_in: np.ndarray | None = None):
    """Per-link external moments (N, L, 3) of the friction terms (world); ``red_couple``
    (N, r) with the reducers' input axes ``red_axis_in`` (N, r, 3, world) adds their couples."""
    out = np.zeros(motion.omega.shape)
    if red_couple is not None:
        rs = mech.reducers
        cu = red_couple[..., None] * red_axis_in
        for r in range(rs.count):
            out[:, rs.link_in[r]] += cu[:, r]
            out[:, rs.housing[r]] -= cu[:, r]
    gs = mech.gears
    if gs.count:
        cw = couple[..., None] * mesh_dir_world
        for u in range(gs.count):
            out[:, gs.link_j[u]] += cw[:, u]
            out[:, gs.link_k[u]] -= cw[:, u]
    axial = np.array(bearing)
    axial[:, mech.actuator_joint] += rotor
    am = axial[..., None] * axis
    for j in range(mech.n_joints):
        out[:, j + 1] += am[:, j]
        out[:, mech.parent[j + 1]] -= am[:, j]
    return out


def _relative_change(x, x_new, m) -> float:
    worst = 0.0
    for part in (slice(0, m), slice(m, x.shape[1])):
        a, b = x[:, part], x_new[:, part]
        if a.size == 0:
            continue
        peak = max(np.abs(b).max(), 1e-300)
        worst = max(worst, float(np.abs(b - a).max() / peak))
    return worst


def losses(mech, fm, omega_jc, rate, couple, bearing, rotor, iterations, change,
           t, red_couple=None, tau=None) -> FrictionLoads:
    """The loss power of each term (W, >= 0)."""
    kappa = fm.mesh_kappa
    mesh_loss = -couple * omega_jc * kappa
    bearing_loss = -bearing * rate
    rotor_loss = -rotor * rate[:, mech.actuator_joint]
    pitch = mech.gears.radius_j * t * omega_jc           # into j at the pitch point
    into_j = pitch + couple * fm.couple_dir[:, 2] * omega_jc
    into_k = -pitch - couple * (fm.couple_dir[:, 2] - kappa) * omega_jc
    red = {}
    if red_couple is not None:         # reducers: loss -c omega_in; input = |the driving side's power|
        rs = mech.reducers
        omega_in = rate @ rs.rotation_in.T
        p_out = tau * (rate @ rs.rotation_out.T)      # the reducer's power into the output
        p_in = (tau / rs.ratio - red_couple) * omega_in   # the input's power into the reducer
        red = {"reducer_couple": red_couple, "reducer_loss": -red_couple * omega_in,
               "reducer_input": np.maximum(np.abs(p_in), np.abs(p_out))}
    return FrictionLoads(couple, mesh_loss, bearing, bearing_loss, rotor, rotor_loss,
                         iterations, change, np.maximum(np.abs(into_j), np.abs(into_k)), **red)


def energy_sums(r, acc: dict | None = None) -> dict:
    """Running sums over the samples of a Results (chunks add up): per pair the loss and
    the driving gear's input power, per joint and actuator the loss, and the motors' |P|."""
    f = r.friction
    add = {"mesh_loss": f.mesh_loss.sum(axis=0), "mesh_input": f.mesh_input.sum(axis=0),
           "bearing_loss": f.bearing_loss.sum(axis=0), "rotor_loss": f.rotor_loss.sum(axis=0),
           "motor_abs_power": np.abs(r.motor_power.array).sum(axis=0),
           "samples": r.samples, "iterations": f.iterations, "change": f.change}
    r_count = r.mechanism.reducers.count
    for key in ("reducer_loss", "reducer_input"):     # reducers: zero when lossless
        v = getattr(f, key)
        add[key] = v.sum(axis=0) if v is not None else np.zeros(r_count)
    if acc is None:
        return add
    out = {k: acc[k] + add[k] for k in add if k not in ("iterations", "change")}
    out["iterations"] = max(acc["iterations"], add["iterations"])
    out["change"] = max(acc["change"], add["change"])
    return out


def friction_summary(mech, acc: dict) -> dict:
    """summary.json "friction": per pair its mean efficiency over the motion (1 - loss
    energy / input energy, sample-weighted), per transmission line the product of its
    pairs' mean efficiencies, and the mean loss powers."""
    n = max(acc["samples"], 1)
    pairs = {}
    for u, name in enumerate(mech.gears.names):
        e_in = acc["mesh_input"][u]
        pairs[name] = {"mean_efficiency": float(1 - acc["mesh_loss"][u] / e_in) if e_in > 0 else 1.0,
                       "nominal_efficiency": float(mech.friction.mesh_efficiency[u]),
                       "mean_loss": float(acc["mesh_loss"][u] / n)}
    reducers = {}
    red_eta = mech.friction.reducer_efficiency
    for k, name in enumerate(mech.reducers.names):
        e_in = acc["reducer_input"][k]
        reducers[name] = {"mean_efficiency": float(1 - acc["reducer_loss"][k] / e_in)
                          if e_in > 0 else 1.0,
                          "nominal_efficiency": float(red_eta[k]) if k < red_eta.size else 1.0,
                          "mean_loss": float(acc["reducer_loss"][k] / n)}
    elements = {**pairs, **reducers}       # a line's edges: gear pairs and reducers
    lines = {}
    for line in mech.topology.lines:
        eff = 1.0
        for p in line.gear_pairs:
            eff *= elements[p]["mean_efficiency"]
        lines[line.actuator] = {"gear_pairs": list(line.gear_pairs), "mean_efficiency": eff}
    fixed_point = {"iterations": int(acc["iterations"]), "relative_change": float(acc["change"]),
                   "tolerance": TOLERANCE}
    if not acc["change"] <= TOLERANCE:
        fixed_point["warning"] = (
            f"friction: the fixed point did not converge (relative change {acc['change']:.3g},"
            f" tolerance {TOLERANCE:g}): the friction grows faster than the loads it causes"
            " (a self-locking joint or mesh?); the lossy results are not a solution")
    return {
        "gear_pairs": pairs, "lines": lines,
        "bearings": {j: {"mean_loss": float(acc["bearing_loss"][k] / n)}
                     for k, j in enumerate(mech.joint_names)},
        "rotors": {a: {"mean_loss": float(acc["rotor_loss"][k] / n)}
                   for k, a in enumerate(mech.actuator_names)},
        **({"reducers": reducers} if reducers else {}),
        "mean_power_loss": float((acc["mesh_loss"].sum() + acc["bearing_loss"].sum()
                                  + acc["rotor_loss"].sum() + acc["reducer_loss"].sum()) / n),
        "mean_motor_abs_power": float(acc["motor_abs_power"].sum() / n),
        "speed_scale": float(mech.friction.speed_scale),
        "fixed_point": fixed_point,
    }
