"""The gear pairs of a mechanism file compiled into a :class:`~.mechanism.GearSet`: each
pair's gear axes fixed in its carrier (the coaxial condition), its mesh geometry (kind,
pitch point, radii, cone angles, signed ratio), pressure angle, force coefficients, and the
joint-rate rows of its rolling condition.
"""
from __future__ import annotations

import numpy as np

from .frames import inverse_transform
from .gearing import GeometryError, mesh_geometry
from .mechanism import GearSet
from .plausibility import BIG_PITCH_RADIUS, pitch_hint
from .topology import Line3, relative_axis, tree_path

DEFAULT_PRESSURE_ANGLE_DEG = 20.0
MAX_TEETH = 100_000



def gear_axis(ctx, path, parent, labels, joint_lines, carrier: int, link: int,
               order: list[str]) -> tuple[Line3, dict[int, float]]:
    """The gear axis of ``link`` in a pair carried by ``carrier`` (coaxial condition), and
    the ±1 coefficients of the joint rates giving its rotation relative to the carrier."""
    up, down = tree_path(parent, carrier, link)
    if not up + down:
        raise ctx.fail(path, f"the carrier '{order[carrier]}' is the gear's own link; the"
                       " carrier is the link in which the contact point (and both gear axes)"
                       " are fixed, and both gears must turn relative to it")
    axis, coefs, off = relative_axis(parent, labels, joint_lines, carrier, link)
    if off is not None:
        jname = ctx.joint_into(order[off + 1])
        raise ctx.fail(path, f"the axis of '{order[link]}' is not fixed in the carrier"
                       f" '{order[carrier]}': joint '{jname}' on the path between them"
                       " turns about another axis (coaxial condition); pick the link that"
                       " holds both gear axes as the carrier")
    return axis, coefs


def gear_set(ctx, order, parent, labels, joint_lines, T, scale, joint_of=None, warnings=None,
           to_internal=None):
    spec = ctx.spec
    gears = spec.gears or {}
    index = {name: i for i, name in enumerate(order)}
    names, rows, geo, links, carriers, teeth, typed_local, phis, axes_k = ([] for _ in range(9))
    for gname, gear in gears.items():
        base = ("gears", gname)
        for w, lname in enumerate(gear.links):
            if lname not in index:
                raise ctx.fail(base + ("links", w), f"'{lname}' is not a link")
        if gear.links[0] == gear.links[1]:
            raise ctx.fail(base + ("links",), "a gear pair joins two different links")
        for w, z in enumerate(gear.teeth):
            if z > MAX_TEETH:
                raise ctx.fail(base + ("teeth", w), f"{z} teeth: a gear has at most {MAX_TEETH}")
        if gear.carrier not in index:
            raise ctx.fail(base + ("carrier",), f"'{gear.carrier}' is not a link")
        j, k, c = index[gear.links[0]], index[gear.links[1]], index[gear.carrier]
        axis_j, rel_j = gear_axis(ctx, base + ("carrier",), parent, labels, joint_lines, c, j, order)
        axis_k, rel_k = gear_axis(ctx, base + ("carrier",), parent, labels, joint_lines, c, k, order)
        contact = np.array(gear.contact, dtype=float)
        if to_internal is not None:             # file frame of the carrier -> internal
            E_inv = inverse_transform(to_internal[c])
            contact = E_inv[:3, :3] @ contact + E_inv[:3, 3]
        contact_world = T[c][:3, :3] @ contact + T[c][:3, 3]
        try:
            g = mesh_geometry(axis_j, axis_k, contact_world, tuple(gear.teeth), 1e-9 * scale)
        except GeometryError as exc:
            radius = max(np.linalg.norm(contact_world - a.point - np.dot(contact_world - a.point,
                                                                       a.direction) * a.direction)
                         for a in (axis_j, axis_k))
            hint = (pitch_hint(ctx, parent, order, joint_of, j, k, base, gear.contact)
                    if joint_of is not None and radius > BIG_PITCH_RADIUS else "")
            raise ctx.fail(base + (exc.key,), str(exc) + (f"; a pitch radius of {radius:.4g} m:"
                                                           f" {hint}" if hint else "")) from None
        if warnings is not None and joint_of is not None and max(g.radius_j, g.radius_k) > BIG_PITCH_RADIUS:
            hint = pitch_hint(ctx, parent, order, joint_of, j, k, base, gear.contact)
            warnings.append(f"gear pair {gname} has a pitch radius of"
                            f" {max(g.radius_j, g.radius_k):.4g} m" + (f": {hint}" if hint else ""))
        phi = (gear.pressure_angle * ctx.to_rad if gear.pressure_angle is not None
               else np.deg2rad(DEFAULT_PRESSURE_ANGLE_DEG))
        if not 0 < phi < np.deg2rad(45):
            raise ctx.fail(base + ("pressure_angle",), "pressure angle must be between 0 and 45"
                           " degrees (20 is standard)")
        names.append(gname)
        rows.append((rel_j, rel_k))
        geo.append(g)
        links.append((j, k))
        carriers.append(c)
        teeth.append(gear.teeth)
        typed_local.append(contact)
        phis.append(phi)
        axes_k.append(axis_k.direction)
    m = len(names)
    Rc = np.array([T[c][:3, :3] for c in carriers]).reshape(m, 3, 3)
    oc = np.array([T[c][:3, 3] for c in carriers]).reshape(m, 3)
    to_c = lambda v: np.einsum("mji,mj->mi", Rc, v)       # world vector -> carrier frame
    point = np.array([g.point for g in geo]).reshape(m, 3)
    frame = np.array([g.frame for g in geo]).reshape(m, 3, 3)
    tanphi = np.tan(np.array(phis))
    cone_j = np.array([g.cone_j for g in geo])
    s = np.array([g.side_s for g in geo])
    delta = np.array([g.apex_delta for g in geo])
    gs = GearSet(
        names=tuple(names), link_j=np.array([l[0] for l in links], dtype=int),
        link_k=np.array([l[1] for l in links], dtype=int),
        carrier=np.array(carriers, dtype=int), kind=tuple(g.kind for g in geo),
        teeth=np.array(teeth, dtype=int).reshape(m, 2),
        contact_in_carrier=to_c(point - oc), contact_typed=np.array(typed_local).reshape(m, 3),
        mesh_rot_in_carrier=np.einsum("mji,mjk->mik", Rc, frame),
        axis_k_in_carrier=to_c(np.array(axes_k).reshape(m, 3)),
        radius_j=np.array([g.radius_j for g in geo]), radius_k=np.array([g.radius_k for g in geo]),
        cone_j=cone_j, cone_k=np.array([g.cone_k for g in geo]), side_s=s, apex_delta=delta,
        tan_pressure=tanphi, ratio=np.array([g.ratio for g in geo]),
        rotation_j=rate_rows([r[0] for r in rows], len(parent) - 1),
        rotation_k=rate_rows([r[1] for r in rows], len(parent) - 1),
        radial_coef=-s * tanphi * np.cos(cone_j), axial_coef=delta * tanphi * np.sin(cone_j))
    return gs, rows, point, frame


def rate_rows(coefs: list[dict[int, float]], n_joints: int) -> np.ndarray:
    out = np.zeros((len(coefs), n_joints))
    for u, c in enumerate(coefs):
        for j, v in c.items():
            out[u, j] += v
    return out
