"""The compiled friction model (docs/theory.md section 10): constant arrays per gear pair,
per joint and per actuator, built once from the validated spec.

Mesh: an efficiency eta per pair (given, or 1 - mu H_V with the tooth loss factor H_V of
ISO/TR 14179-2) and the constants of the loss couple: its direction ``couple_dir`` in the
mesh frame (the moment of the contact force moved along the pitch tangent, per unit
offset and per unit |t|) and the denominators D+ (k drives) and D- (j drives) of the
couple law. Joints: bearing friction coefficient, diameter and drag. Actuators: rotor
viscous and Coulomb friction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class FrictionModel:
    speed_scale: float            # omega_s (rad/s) of the regularisation tanh(omega / omega_s)
    mesh_efficiency: np.ndarray   # (m,) eta per pair (1: lossless)
    mesh_h_v: np.ndarray          # (m,) ISO/TR 14179-2 tooth loss factor H_V (nan when eta given)
    couple_dir: np.ndarray        # (m, 3) w = y x f/|t| in the mesh frame: [axial_coef, 0, -radial_coef]
    mesh_d_plus: np.ndarray       # (m,) a - eta b (k drives j)
    mesh_d_minus: np.ndarray      # (m,) eta a - b (j drives k)
    mesh_kappa: np.ndarray        # (m,) a - b: loss power = -c omega_jc kappa
    bearing_mu: np.ndarray        # (J,)
    bearing_diameter: np.ndarray  # (J,) m
    bearing_drag: np.ndarray      # (J,) N m
    rotor_viscous: np.ndarray     # (n_act,) N m s/rad
    rotor_coulomb: np.ndarray     # (n_act,) N m
    reducer_efficiency: np.ndarray = field(default_factory=lambda: np.ones(0))
    # ^ (r,) eta per reducer (1: lossless); its loss couple acts on the input about its axis

    @property
    def has_reducer_loss(self) -> bool:
        """A reducer has an efficiency < 1 (the compiled kernels do not have its couple yet)."""
        return bool(np.any(self.reducer_efficiency < 1.0))

    @property
    def active(self) -> bool:
        return bool(np.any(self.mesh_efficiency < 1.0) or np.any(self.bearing_mu > 0)
                    or np.any(self.bearing_drag > 0) or np.any(self.rotor_viscous > 0)
                    or np.any(self.rotor_coulomb > 0) or self.has_reducer_loss)


def contact_ratios(z1: float, z2: float, alpha: float, internal: bool) -> tuple[float, float]:
    """Addendum contact ratios (eps_1, eps_2) of standard full-depth teeth (addendum one
    module, no profile shift) of pinion z1 and wheel z2 (the ring when ``internal``)."""
    def tan_tip(z: float, sign: float) -> float:
        c = z * math.cos(alpha) / (z + sign * 2.0)
        return math.tan(math.acos(min(c, 1.0)))
    t = math.tan(alpha)
    e1 = z1 / (2 * math.pi) * (tan_tip(z1, 1.0) - t)
    if internal:
        e2 = z2 / (2 * math.pi) * (t - tan_tip(z2, -1.0))
    else:
        e2 = z2 / (2 * math.pi) * (tan_tip(z2, 1.0) - t)
    return e1, e2


def tooth_loss_factor(z1: float, z2: float, alpha: float, internal: bool = False) -> float:
    """H_V of ISO/TR 14179-2 (Ohlendorf) for straight teeth, pinion z1 <= wheel z2:
    H_V = pi (u +- 1)/(z1 u) (1 - eps_a + eps_1^2 + eps_2^2), u = z2/z1, '-' internal."""
    e1, e2 = contact_ratios(z1, z2, alpha, internal)
    u = z2 / z1
    return math.pi * (u - 1.0 if internal else u + 1.0) / (z1 * u) * (1 - (e1 + e2) + e1 * e1 + e2 * e2)


def _mesh_efficiency(spec_gear, gs, u: int) -> tuple[float, float]:
    if spec_gear.efficiency is not None:
        return spec_gear.efficiency, math.nan
    if spec_gear.friction is None or spec_gear.friction.mu == 0.0:
        return 1.0, math.nan
    zj, zk = (float(z) for z in gs.teeth[u])
    alpha = math.atan(float(gs.tan_pressure[u]))
    internal = gs.kind[u] == "internal"
    if gs.kind[u] == "bevel":              # the virtual (back-cone) spur pair
        zj, zk = zj / math.cos(float(gs.cone_j[u])), zk / math.cos(float(gs.cone_k[u]))
    if internal:
        ring_is_j = gs.side_s[u] < 0
        z1, z2 = (zk, zj) if ring_is_j else (zj, zk)
    else:
        z1, z2 = min(zj, zk), max(zj, zk)
    h_v = tooth_loss_factor(z1, z2, alpha, internal)
    return 1.0 - spec_gear.friction.mu * h_v, h_v


def build_friction(spec, joint_names, actuator_names, gs, fail) -> FrictionModel | None:
    """The friction model of a spec, or None when the file gives no friction at all.
    ``fail(path, message)`` makes the loader's error for a key."""
    gears = spec.gears or {}
    any_key = (any(g.friction is not None or g.efficiency is not None for g in gears.values())
               or any(j.bearing is not None and j.bearing.friction is not None
                      for j in spec.joints.values())
               or any(a.friction is not None for a in spec.actuators.values())
               or any(r.efficiency is not None for r in (spec.reducers or {}).values()))
    if not any_key:
        return None
    m = gs.count
    eta, h_v = np.ones(m), np.full(m, np.nan)
    w = np.zeros((m, 3))
    d_plus, d_minus, kappa_all = np.ones(m), np.ones(m), np.zeros(m)
    for u, name in enumerate(gs.names):
        eta[u], h_v[u] = _mesh_efficiency(gears[name], gs, u)
        if not 0.0 < eta[u] <= 1.0:
            raise fail(("gears", name, "friction", "mu"), f"gives a mesh efficiency of"
                       f" {eta[u]:.4g} (H_V = {h_v[u]:.4g}); the mean flank friction coefficient"
                       " must be well below 1/H_V")
        w[u] = [gs.axial_coef[u], 0.0, -gs.radial_coef[u]]
        u_k = gs.mesh_rot_in_carrier[u].T @ gs.axis_k_in_carrier[u]   # k's axis, mesh frame
        a = w[u, 2]                        # w . z_j
        b = float(gs.ratio[u]) * float(w[u] @ u_k)
        kappa = kappa_all[u] = a - b
        d_plus[u], d_minus[u] = a - eta[u] * b, eta[u] * a - b
        if eta[u] < 1.0 and not (kappa * d_plus[u] > 0 and kappa * d_minus[u] > 0
                                 and abs(kappa) > 1e-9):
            key = "efficiency" if gears[name].efficiency is not None else "friction"
            raise fail(("gears", name, key), f"an efficiency of {eta[u]:.4g} cannot be reached"
                       " by friction at this mesh (its sliding is too small for the loss:"
                       " an internal pair of nearly equal radii); give a higher efficiency")
    J = len(joint_names)
    mu, dia, drag = np.zeros(J), np.ones(J), np.zeros(J)
    for jj, jname in enumerate(joint_names):
        b = spec.joints[jname].bearing
        if b is not None and b.friction is not None:
            mu[jj], dia[jj], drag[jj] = b.friction.mu, b.friction.diameter, b.friction.drag
    na = len(actuator_names)
    visc, coul = np.zeros(na), np.zeros(na)
    for a_i, aname in enumerate(actuator_names):
        f = spec.actuators[aname].friction
        if f is not None:
            visc[a_i], coul[a_i] = f.viscous, f.coulomb
    red_eta = np.array([1.0 if r.efficiency is None else float(r.efficiency)
                        for r in (spec.reducers or {}).values()], dtype=float)
    return FrictionModel(float(spec.friction_speed_scale), eta, h_v, w, d_plus, d_minus,
                         kappa_all, mu, dia, drag, visc, coul, red_eta)


TYPICAL = {"mesh_mu": 0.05, "bearing_mu": 0.0015, "bearing_diameter": 0.03,
           "bearing_drag": 0.02, "rotor_viscous": 2e-4, "rotor_coulomb": 0.01}


def with_friction(spec, *, mesh_mu: float | None = TYPICAL["mesh_mu"],
                  efficiency: float | None = None,
                  bearing_mu: float = TYPICAL["bearing_mu"],
                  bearing_diameter: float = TYPICAL["bearing_diameter"],
                  bearing_drag: float = TYPICAL["bearing_drag"],
                  rotor_viscous: float = TYPICAL["rotor_viscous"],
                  rotor_coulomb: float = TYPICAL["rotor_coulomb"], speed_scale: float | None = None):
    """A copy of a validated MechanismSpec with the same friction on every gear pair
    (``efficiency`` if given, else ``mesh_mu``), every joint's bearing and every actuator
    (the worked example's and the tests' typical coefficients; SI)."""
    from ..schema import MechanismSpec
    data = spec.model_dump(exclude={"units"})
    for g in (data.get("gears") or {}).values():
        g["friction"] = None if efficiency is not None else {"mu": mesh_mu}
        g["efficiency"] = efficiency
    for j in data["joints"].values():
        b = j.get("bearing") or {}
        b["friction"] = {"mu": bearing_mu, "diameter": bearing_diameter, "drag": bearing_drag}
        j["bearing"] = b
    for a in data["actuators"].values():
        a["friction"] = {"viscous": rotor_viscous, "coulomb": rotor_coulomb}
    if speed_scale is not None:
        data["friction_speed_scale"] = speed_scale
    return MechanismSpec.model_validate(data)
