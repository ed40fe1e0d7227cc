"""Masses, centres of mass and inertia tensors of the links in their internal frames (SI),
with the payload lumped into the end effector; the rules on secondary links (axisymmetric,
centre of mass on the axis).
"""
from __future__ import annotations

import numpy as np

from .context import CompileContext
from .frames import inverse_transform
from .plausibility import check_inertia



def mass_properties(ctx: CompileContext, order: list[str], n: int, to_internal: np.ndarray | None = None):
    """Masses, centres of mass and inertias in the internal link frames; ``to_internal``
    (L, 4, 4) holds E_i with N_i = U_i E_i (None: every link frame is its file frame)."""
    spec = ctx.spec
    L = len(order)
    mass, com, inertia = np.zeros(L), np.zeros((L, 3)), np.zeros((L, 3, 3))
    for i, name in enumerate(order):
        link = spec.links[name]
        mass[i] = link.mass
        com[i] = link.com
        inertia[i] = np.array(link.inertia.matrix())
        if to_internal is not None:
            E_inv = inverse_transform(to_internal[i])
            com[i] = E_inv[:3, :3] @ com[i] + E_inv[:3, 3]
            if not (i > n and link.inertia.axial is not None):   # {axial, transverse}: about the axis
                inertia[i] = E_inv[:3, :3] @ inertia[i] @ E_inv[:3, :3].T
                inertia[i] = 0.5 * (inertia[i] + inertia[i].T)
        path = ("links", name, "inertia")
        if i > n and link.inertia.xx is not None:
            I = inertia[i]
            scale = max(float(np.abs(I).max()), 1e-300)
            if (abs(I[0, 0] - I[1, 1]) > 1e-9 * scale or
                    max(abs(I[0, 1]), abs(I[0, 2]), abs(I[1, 2])) > 1e-9 * scale):
                about = ("z axis (xx = yy, xy = xz = yz = 0)" if to_internal is None else
                         "joint axis (its inertia the same about every line through the centre"
                         " of mass perpendicular to the axis)")
                raise ctx.fail(path, f"secondary link '{name}' must be axisymmetric about its"
                               f" {about}; write {{axial: J, transverse: I}}")
        elif i <= n and link.inertia.axial is not None and i > 0:
            pass    # {axial, transverse} on a primary link: diag(I, I, J), allowed
        check_inertia(ctx, path, inertia[i])
        if i > n and np.hypot(com[i, 0], com[i, 1]) > 1e-9:
            raise ctx.fail(("links", name, "com"), f"secondary link '{name}' must have its"
                           " centre of mass on its axis: com = [0, 0, z]")
    payload = spec.payload
    if payload is not None and payload.mass > 0 or (payload is not None and
                                                     any(payload.inertia.matrix()[k][k] for k in range(3))):
        ip = np.array(payload.inertia.matrix())
        check_inertia(ctx, ("payload", "inertia"), ip)
        ee = n
        m1, m2 = mass[ee], payload.mass
        c1, c2 = com[ee], np.array(payload.com)
        mt = m1 + m2
        c = (m1 * c1 + m2 * c2) / mt if mt > 0 else c1
        def shifted(I, m, d):
            return I + m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        inertia[ee] = shifted(inertia[ee], m1, c1 - c) + shifted(ip, m2, c2 - c)
        mass[ee], com[ee] = mt, c
    return mass, com, inertia
