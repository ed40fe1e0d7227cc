"""What the 3-D view draws, as plain arrays (world frame, m): no plotting library here.

Everything comes from the compiled :class:`~grmtool.model.mechanism.Mechanism` and the
model's own forward kinematics (:func:`grmtool.dynamics.kinematics.link_motion`,
:func:`~grmtool.dynamics.kinematics.joint_axes`, :func:`~grmtool.dynamics.loads.mesh_placement`);
the gears are placed from the GearSet's constant geometry in the carrier frame (pitch
point, mesh frame, pitch radii, cone angles). Poses are (P, n) primary joint angles.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.kinematics import joint_axes, link_motion
from ..dynamics.loads import mesh_placement
from ..model.mechanism import Mechanism

RIM_POINTS = 48


@dataclass(frozen=True)
class GearShape:
    """One gear of one pair, constant in the pair's carrier frame."""

    pair: int                 # index of the gear pair
    side: int                 # 0: gear j (actuator side), 1: gear k
    link: int                 # link the gear is fixed to
    centre: np.ndarray        # (3,) centre of the pitch circle, carrier frame
    axis: np.ndarray          # (3,) unit gear axis (the sense its rotation is counted in)
    ref: np.ndarray           # (3,) unit radius from the centre to the pitch point
    radius: float             # pitch radius, m
    cone: float               # pitch cone angle psi, rad (0 for spur and ring gears)
    apex: np.ndarray | None   # (3,) cone apex (bevel), carrier frame
    teeth: int
    ring: bool                # the internal gear of an internal pair


def gear_shapes(mech: Mechanism) -> list[GearShape]:
    """Both gears of every pair: centre, axis, radius and cone from the GearSet.

    Gear j: centre = pitch point - r_j x (the mesh frame's x runs from j's centre to the
    pitch point, z along j's axis). Gear k: on a parallel axis r_k beyond the pitch point
    (external) or r_k back from it (internal: both centres lie on the same side); bevel:
    the foot of the pitch point on k's axis through the common cone apex, which lies
    r_j / tan(psi_j) from j's centre on j's -delta z side."""
    gs = mech.gears
    out = []
    for u in range(gs.count):
        p = gs.contact_in_carrier[u]
        R = gs.mesh_rot_in_carrier[u]
        x, z = R[:, 0], R[:, 2]
        uk = gs.axis_k_in_carrier[u] / np.linalg.norm(gs.axis_k_in_carrier[u])
        rj, rk = float(gs.radius_j[u]), float(gs.radius_k[u])
        cj = p - rj * x
        kind = gs.kind[u]
        apex = None
        if kind == "bevel":
            apex = cj - gs.apex_delta[u] * rj / np.tan(gs.cone_j[u]) * z
            ck = apex + np.dot(p - apex, uk) * uk
        elif kind == "internal":
            ck = p - rk * x
        else:
            ck = p + rk * x
        ring_j = kind == "internal" and gs.side_s[u] < 0
        ring_k = kind == "internal" and gs.side_s[u] > 0
        out.append(GearShape(u, 0, int(gs.link_j[u]), cj, z, x, rj, float(gs.cone_j[u]), apex,
                             int(gs.teeth[u, 0]), ring_j))
        ref_k = (p - ck) / np.linalg.norm(p - ck)
        out.append(GearShape(u, 1, int(gs.link_k[u]), ck, uk, ref_k, rk, float(gs.cone_k[u]),
                             apex, int(gs.teeth[u, 1]), ring_k))
    return out


@dataclass(frozen=True)
class Scene:
    """Every pose's geometry, world frame. P poses; L links; J joints; m pairs.

    ``link_paths[l]``: (P, k, 3) polyline of link l's body through its joint frames, NaN
    rows separating pieces; ``rot``/``origin``: (P, L, 3, 3)/(P, L, 3) link frames;
    ``axis_dir``/``axis_point``: (P, J, 3) joint axes; ``contact``: (P, m, 3) pitch points;
    ``gear_rim``: per gear shape (P, RIM_POINTS + 1, 3) pitch circle; ``gear_inner``: the
    inner circle of a bevel gear's face (or None); ``gear_mark``: (P, 2, 3) a spoke fixed
    in the gear (shows it turning); ``gear_centre``: (P, 3); ``joint_angle``: (P, J)."""

    t: np.ndarray | None
    theta: np.ndarray
    joint_angle: np.ndarray
    rot: np.ndarray
    origin: np.ndarray
    link_paths: list[np.ndarray]
    axis_dir: np.ndarray
    axis_point: np.ndarray
    contact: np.ndarray
    gears: list[GearShape]
    gear_centre: list[np.ndarray]
    gear_rim: list[np.ndarray]
    gear_inner: list[np.ndarray | None]
    gear_mark: list[np.ndarray]
    size: float                 # characteristic size of the mechanism, m


def _in_world(rot: np.ndarray, origin: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Points p (..., 3) fixed in a frame (rot (P, 3, 3), origin (P, 3)) -> (P, ..., 3)."""
    return origin[:, None, :] + np.einsum("pij,kj->pki", rot, np.atleast_2d(p))


def _circle(centre, axis, ref, radius, n=RIM_POINTS) -> np.ndarray:
    """(n + 1, 3) closed circle about ``axis`` starting at ``ref``."""
    w = np.cross(axis, ref)
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    return centre + radius * (np.cos(a)[:, None] * ref + np.sin(a)[:, None] * w)


def _spin(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: v (3,) turned by angle (P,) about unit axis (3,) -> (P, 3)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + np.outer(1 - c[:, 0], axis * np.dot(axis, v))


def link_body_points(mech: Mechanism, motion, gears: list[GearShape],
                     gear_centre: list[np.ndarray]) -> list[np.ndarray]:
    """Each link's body as a polyline through its joint frames (P, k, 3), pieces separated
    by NaN rows: a primary link runs from its joint's point o_{i-1} along z_{i-1} (the D-H
    offset d) and then along x_i (the length a) to o_i; every link also reaches to the
    origins of the joints it carries and to the centres of its gears."""
    P = motion.origin.shape[0]
    L = mech.n_links
    n = mech.n_primary
    nan = np.full((P, 1, 3), np.nan)
    pieces: list[list[np.ndarray]] = [[] for _ in range(L)]
    for i in range(1, L):
        p = mech.parent[i]
        if i <= n:
            # the elbow: o_i's foot on joint i's axis, o_{i-1} + ((o_i - o_{i-1}) . z) z
            # (= o_i - a x_i for a D-H joint; also on the axis for an origin/axis joint)
            z = motion.rot[:, p, :, 2]
            along = np.einsum("pk,pk->p", motion.origin[:, i] - motion.origin[:, p], z)
            elbow = motion.origin[:, p] + along[:, None] * z
            pieces[i].append(np.stack([motion.origin[:, p], elbow, motion.origin[:, i]], axis=1))
        else:
            # a secondary link's frame sits on its axis; the carrier reaches to it
            pieces[p].append(np.stack([motion.origin[:, p], motion.origin[:, i]], axis=1))
    for g, c in zip(gears, gear_centre):
        own = motion.origin[:, g.link] if g.link > n or g.link == 0 else motion.origin[:, mech.parent[g.link]]
        pieces[g.link].append(np.stack([own, c], axis=1))
    out = []
    for i in range(L):
        if not pieces[i]:
            out.append(np.zeros((P, 0, 3)))
            continue
        parts = []
        for k, piece in enumerate(pieces[i]):
            if k:
                parts.append(nan)
            parts.append(piece)
        out.append(np.concatenate(parts, axis=1))
    return out


def build_scene(mech: Mechanism, theta: np.ndarray, t: np.ndarray | None = None) -> Scene:
    """The geometry of ``mech`` at every pose ``theta`` (P, n) rad (primary joints)."""
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    P = theta.shape[0]
    zero = np.zeros_like(theta)
    motion = link_motion(mech, theta, zero, zero)
    q = theta @ mech.G.T                                   # (P, J) every joint's angle
    direction, point = joint_axes(mech, motion)
    gs = mech.gears
    contact = (mesh_placement(mech, motion)[1] if gs.count else np.zeros((P, 0, 3)))
    shapes = gear_shapes(mech)
    centres, rims, inners, marks = [], [], [], []
    for g in shapes:
        c = gs.carrier[g.pair]
        R, o = motion.rot[:, c], motion.origin[:, c]
        rim_c = _circle(g.centre, g.axis, g.ref, g.radius)
        rims.append(_in_world(R, o, rim_c))
        centres.append(_in_world(R, o, g.centre)[:, 0])
        inner = None
        if g.apex is not None:                       # the bevel's face: 30 % of the cone length
            shrink = 0.7
            inner_c = g.apex + shrink * (rim_c - g.apex)
            inner = _in_world(R, o, inner_c)
        inners.append(inner)
        rows = gs.rotation_j if g.side == 0 else gs.rotation_k
        angle = q @ rows[g.pair]
        tip = g.centre + g.radius * _spin(g.ref, g.axis, angle)     # (P, 3) carrier frame
        tip_w = o + np.einsum("pij,pj->pi", R, tip)
        marks.append(np.stack([centres[-1], tip_w], axis=1))
    paths = link_body_points(mech, motion, shapes, centres)
    pts = [motion.origin[0]] + [r[0] for r in rims] + [p[0][np.isfinite(p[0, :, 0])] for p in paths]
    allp = np.concatenate([x.reshape(-1, 3) for x in pts])
    size = float(np.max(np.ptp(allp, axis=0))) if allp.size else 1.0
    return Scene(t=None if t is None else np.asarray(t, dtype=float), theta=theta, joint_angle=q,
                 rot=motion.rot, origin=motion.origin, link_paths=paths, axis_dir=direction,
                 axis_point=point, contact=contact, gears=shapes, gear_centre=centres,
                 gear_rim=rims, gear_inner=inners, gear_mark=marks, size=max(size, 1e-6))


def display_indices(samples: int, frames: int = 120) -> np.ndarray:
    """At most ``frames`` evenly spread sample indices, first and last included (display
    only: the data files are never thinned)."""
    if samples <= frames:
        return np.arange(samples)
    return np.unique(np.round(np.linspace(0, samples - 1, frames)).astype(int))
