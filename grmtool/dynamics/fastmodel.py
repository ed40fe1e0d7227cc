"""The Mechanism's constants flattened into plain arrays (one per quantity, link or
mesh order), from which :mod:`.emit` writes the compiled kernels; built once per
Mechanism object and kept beside it (a weak reference: no cache keeps a Mechanism
alive)."""
from __future__ import annotations

import hashlib
import weakref
from dataclasses import dataclass, fields, replace

import numpy as np


@dataclass(frozen=True)
class FastModel:
    """The Mechanism's constants flattened into plain arrays for the compiled kernel."""

    n: int
    parent: np.ndarray
    theta_offset: np.ndarray
    rx: np.ndarray           # (L, 9)
    p_child: np.ndarray      # (L, 3)
    fixed_rot: np.ndarray    # (L, 9)
    fixed_origin: np.ndarray  # (L, 3)
    mass: np.ndarray
    com: np.ndarray          # (L, 3)
    inertia: np.ndarray      # (L, 9)
    G: np.ndarray            # (J, n)
    bearing_offset: np.ndarray
    act_joint: np.ndarray
    joint_act: np.ndarray    # (J,) actuator index or -1
    gear_c: np.ndarray
    gear_j: np.ndarray
    gear_k: np.ndarray
    mesh_rot: np.ndarray     # (m, 9)
    contact: np.ndarray      # (m, 3)
    radial_coef: np.ndarray
    axial_coef: np.ndarray
    blk_ptr: np.ndarray      # block b: equations/unknowns blk_eq[blk_ptr[b]:blk_ptr[b+1]]
    blk_eq: np.ndarray
    blk_unk: np.ndarray
    blk_inv_ptr: np.ndarray  # inverse of block b: blk_inv[blk_inv_ptr[b]: ...] (row-major b x b)
    blk_inv: np.ndarray
    kn_ptr: np.ndarray       # known unknowns of block b and their coupling rows
    kn_unk: np.ndarray
    kn_coef_ptr: np.ndarray
    kn_coef: np.ndarray      # (b x len(known)) row-major
    gravity: np.ndarray
    load_force: np.ndarray
    load_moment: np.ndarray
    load_point: np.ndarray
    red_in: np.ndarray       # (r,) reducers: input, output, housing links
    red_out: np.ndarray
    red_h: np.ndarray
    red_u_out: np.ndarray    # (r, 3) output axis, housing frame
    red_u_in: np.ndarray     # (r, 3) input axis, housing frame
    red_c_in: np.ndarray     # (r,) input torque per unit output torque, -1/N
    red_c_h: np.ndarray      # (r, 3) housing torque per unit output torque, housing frame
    fr_on: np.ndarray        # (1,) 1 when the model has friction (then the fields below)
    fr_ws: np.ndarray        # (1,) omega_s, speed scale of the regularisation tanh(w / omega_s)
    fr_loss: np.ndarray      # (m,) 1 - eta per pair (0: lossless, left out)
    fr_w: np.ndarray         # (m, 3) couple direction w in the mesh frame
    fr_dplus: np.ndarray     # (m,) D+ (k drives j)
    fr_dminus: np.ndarray    # (m,) D- (j drives k)
    fr_kappa: np.ndarray     # (m,) loss power = -c omega_jc kappa
    fr_radius: np.ndarray    # (m,) r_j
    fr_rot_j: np.ndarray     # (m, J) omega_jc = rot_j . joint rates
    fr_mu: np.ndarray        # (J,) bearing friction coefficient
    fr_dia: np.ndarray       # (J,) bearing diameter d
    fr_drag: np.ndarray      # (J,) drag torque
    fr_visc: np.ndarray      # (n_act,) rotor viscous b
    fr_coul: np.ndarray      # (n_act,) rotor Coulomb tau_c


def fast_model(mech) -> FastModel:
    """Flatten ``mech`` once (cache it beside the Mechanism: see :func:`get_fast_model`)."""
    L = mech.n_links
    J = mech.n_joints
    joint_act = -np.ones(J, dtype=np.int64)
    for a, j in enumerate(mech.actuator_joint):
        joint_act[j] = a
    ptr, eq, unk, iptr, inv, kptr, kun, kcp, kco = [0], [], [], [0], [], [0], [], [0], []
    for b in mech.step1_blocks:
        eq += list(b.equations)
        unk += list(b.unknowns)
        ptr.append(len(eq))
        inv += list(np.asarray(b.inverse).ravel())
        iptr.append(len(inv))
        kun += list(b.known)
        kptr.append(len(kun))
        kco += list(np.asarray(b.coupling).ravel())
        kcp.append(len(kco))
    gs, rs = mech.gears, mech.reducers
    c_in, c_h = rs.torque_coefficients()
    f = lambda a, dt=np.float64: np.require(np.asarray(a, dtype=dt), requirements=["C", "W"])
    i64 = np.int64
    return FastModel(
        n=mech.n_primary, parent=f(mech.parent, i64), theta_offset=f(mech.theta_offset),
        rx=f(mech.rot_x_alpha.reshape(L, 9)), p_child=f(mech.p_in_child),
        fixed_rot=f(mech.fixed_rot.reshape(L, 9)), fixed_origin=f(mech.fixed_origin),
        mass=f(mech.mass), com=f(mech.com_in_link), inertia=f(mech.inertia_in_link.reshape(L, 9)),
        G=f(mech.G), bearing_offset=f(mech.bearing_offset), act_joint=f(mech.actuator_joint, i64),
        joint_act=joint_act, gear_c=f(gs.carrier, i64), gear_j=f(gs.link_j, i64),
        gear_k=f(gs.link_k, i64), mesh_rot=f(gs.mesh_rot_in_carrier.reshape(-1, 9)),
        contact=f(gs.contact_in_carrier.reshape(-1, 3)), radial_coef=f(gs.radial_coef),
        axial_coef=f(gs.axial_coef), blk_ptr=f(ptr, i64), blk_eq=f(eq, i64), blk_unk=f(unk, i64),
        blk_inv_ptr=f(iptr, i64), blk_inv=f(inv), kn_ptr=f(kptr, i64), kn_unk=f(kun, i64),
        kn_coef_ptr=f(kcp, i64), kn_coef=f(kco), gravity=f(mech.gravity),
        load_force=f(mech.load_force), load_moment=f(mech.load_moment),
        load_point=f(mech.load_point), red_in=f(rs.link_in, i64), red_out=f(rs.link_out, i64),
        red_h=f(rs.housing, i64), red_u_out=f(rs.axis_out_in_housing.reshape(-1, 3)),
        red_u_in=f(rs.axis_in_in_housing.reshape(-1, 3)), red_c_in=f(c_in),
        red_c_h=f(np.reshape(c_h, (-1, 3))), **_friction_fields(mech, f))


def _friction_fields(mech, f) -> dict:
    """The friction constants (zeros and ``fr_on = 0`` without friction)."""
    m, J, na = mech.gears.count, mech.n_joints, mech.n_actuators
    fr = mech.friction if mech.has_friction else None
    if fr is None:
        z = lambda *shape: f(np.zeros(shape))
        return dict(fr_on=f([0], np.int64), fr_ws=z(1), fr_loss=z(m), fr_w=z(m, 3),
                    fr_dplus=z(m), fr_dminus=z(m), fr_kappa=z(m), fr_radius=z(m),
                    fr_rot_j=z(m, J), fr_mu=z(J), fr_dia=z(J), fr_drag=z(J), fr_visc=z(na),
                    fr_coul=z(na))
    gs = mech.gears
    return dict(fr_on=f([1], np.int64), fr_ws=f([fr.speed_scale]),
                fr_loss=f(1.0 - fr.mesh_efficiency), fr_w=f(fr.couple_dir.reshape(m, 3)),
                fr_dplus=f(fr.mesh_d_plus), fr_dminus=f(fr.mesh_d_minus),
                fr_kappa=f(fr.mesh_kappa), fr_radius=f(gs.radius_j),
                fr_rot_j=f(np.reshape(gs.rotation_j, (m, J))), fr_mu=f(fr.bearing_mu),
                fr_dia=f(fr.bearing_diameter), fr_drag=f(fr.bearing_drag),
                fr_visc=f(fr.rotor_viscous), fr_coul=f(fr.rotor_coulomb))


def _per_mechanism(store: dict, mech) -> dict:
    """A dict of values kept for ``mech`` while it lives: keyed by its id and dropped by
    a weak reference's callback, so that no cache keeps a Mechanism alive."""
    k = id(mech)
    hit = store.get(k)
    if hit is not None and hit[0]() is mech:
        return hit[1]
    d: dict = {}
    store[k] = (weakref.ref(mech, lambda _r, k=k: store.pop(k, None)), d)
    return d


_CACHE: dict = {}


def get_fast_model(mech) -> FastModel:
    """The flattened constants of ``mech``, built once per Mechanism object."""
    d = _per_mechanism(_CACHE, mech)
    fm = d.get("fm")
    if fm is None:
        fm = d["fm"] = fast_model(mech)
    return fm


# ---------------------------------------------------------------- the topology kernel

def _float_fields() -> tuple[str, ...]:
    return tuple(f.name for f in fields(FastModel) if f.name not in _INT_FIELDS and f.name != "n")


_INT_FIELDS = ("parent", "act_joint", "joint_act", "gear_c", "gear_j", "gear_k", "blk_ptr",
               "blk_eq", "blk_unk", "blk_inv_ptr", "kn_ptr", "kn_unk", "kn_coef_ptr",
               "red_in", "red_out", "red_h", "fr_on")


def pattern(c: np.ndarray) -> np.ndarray:
    """Which constants are exactly 0 (0), 1 (1), -1 (2) or any other value (3): those
    that are 0 or ±1 fold in the topology kernel's source too (.symbolic.FOLDED)."""
    return np.select([c == 0.0, c == 1.0, c == -1.0], [0, 1, 2], 3).astype(np.int8)


def topology_key(fm: FastModel) -> str:
    """A digest of what the topology kernel's source depends on: the index tables (links,
    joints, actuators, meshes, step-1 blocks), the shapes of the constant arrays and
    their :func:`pattern`, not the other values."""
    h = hashlib.sha256(f"n={fm.n}".encode())
    for name in _INT_FIELDS:
        a = getattr(fm, name)
        h.update(f"|{name}{a.shape}".encode())
        h.update(np.ascontiguousarray(a, dtype=np.int64).tobytes())
    for name in _float_fields():
        h.update(f"|{name}{getattr(fm, name).shape}".encode())
    h.update(pattern(flat_constants(fm)).tobytes())
    return h.hexdigest()


def flat_constants(fm: FastModel) -> np.ndarray:
    """Every constant of ``fm`` in one vector (the float arrays in field order)."""
    return np.concatenate([getattr(fm, name).ravel() for name in _float_fields()])


TAG0 = 2.0     # a tag is TAG0 + the constant's index: never 0 or ±1


def tagged(fm: FastModel) -> FastModel:
    """``fm`` with each constant that is not 0 or ±1 replaced by ``TAG0`` + its index in
    :func:`flat_constants` (a float that is an exact integer): the topology kernel
    written from it reads, as its argument ``C``, the tags of the constants it uses, in
    order. (The writer in the argument mode looks at a constant's value only to fold 0
    and ±1, which stay, so the source is the same.)"""
    tags, k = {}, 0
    for name in _float_fields():
        a = getattr(fm, name)
        t = TAG0 + np.arange(k, k + a.size, dtype=np.float64).reshape(a.shape)
        tags[name] = np.where(pattern(a) == 3, t, a)
        k += a.size
    return replace(fm, **tags)
