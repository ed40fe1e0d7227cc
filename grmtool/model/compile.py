"""The only spec -> arrays step: validate the loader rules and build the immutable
:class:`~grmtool.model.mechanism.Mechanism` once.

Every rule failure raises :class:`~grmtool.errors.MechanismError` naming the file, the
key path and its YAML line, and saying what would be valid.
"""
from __future__ import annotations

import numpy as np

from ..errors import MechanismError
from ..schema import LineMap, MechanismSpec, key_path
from . import solve_order as so
from .frames import (axis_frame, dh_origin_in_child, dh_rotation, dh_transform,
                     homogeneous, inverse_transform, rot_x, rot_z, rpy_matrix)
from .friction import build_friction
from .gearing import GeometryError, mesh_geometry
from .mechanism import GearSet, Mechanism, Topology
from .symbolic import evaluate, render, symbolic_structure
from .topology import (Line3, axis_labels, canonical_parents, label_name,
                       tree_path)

DEFAULT_PRESSURE_ANGLE_DEG = 20.0
MAX_TEETH = 100_000
MAX_MAGNITUDE = 1e9     # of a number that enters the dynamics (SI): larger is a typo or a unit
SINGULAR_COND = 1e12
WARN_COND = 1e8
MAX_REACH = 10.0        # m: no robot reaches further from its base frame; beyond, a unit slip
BIG_PITCH_RADIUS = 1.0  # m: a gear this large in a robot is a unit slip, named with its entries
BIG_LENGTH = 0.5        # m: D-H lengths this large are named as the likely cause of the two


class _Context:
    def __init__(self, spec: MechanismSpec, lines: LineMap | None, file: str | None):
        self.spec = spec
        self.lines = lines or LineMap()
        self.file = file
        self.to_rad = np.pi / 180.0 if spec.angle_unit == "deg" else 1.0

    def fail(self, path: tuple, message: str) -> MechanismError:
        return MechanismError(message, file=self.file, key=key_path(path) or None,
                              line=self.lines.line_of(path))


# ---------------------------------------------------------------- magnitudes
def _check_magnitudes(ctx: _Context) -> None:
    """Every number that enters the dynamics is at most MAX_MAGNITUDE in size, so that no
    product of them overflows (a 1e300 length would give inf or NaN loads, not an error)."""
    spec = ctx.spec
    values: list[tuple[tuple, float]] = [(("gravity", i), v) for i, v in enumerate(spec.gravity)]

    def body(path, b):
        values.append((path + ("mass",), b.mass))
        values.extend((path + ("com", i), v) for i, v in enumerate(b.com))
        values.extend((path + ("inertia", k), v) for k, v in b.inertia.model_dump().items()
                      if v is not None)

    for name, link in spec.links.items():
        body(("links", name), link)
    if spec.payload is not None:
        body(("payload",), spec.payload)
    for name, joint in spec.joints.items():
        if joint.dh is not None:
            values.extend((("joints", name, "dh", k), v) for k, v in joint.dh.model_dump().items())
        if joint.origin is not None:
            values.extend((("joints", name, "origin", "xyz", i), v)
                          for i, v in enumerate(joint.origin.xyz))
        if joint.bearing is not None:
            values.append((("joints", name, "bearing", "offset"), joint.bearing.offset))
    for name, gear in (spec.gears or {}).items():
        values.extend((("gears", name, "contact", i), v) for i, v in enumerate(gear.contact))
    if spec.load is not None:
        for k in ("force", "moment", "point"):
            values.extend((("load", k, i), v) for i, v in enumerate(getattr(spec.load, k)))
    for path, v in values:
        if abs(v) > MAX_MAGNITUDE:
            raise ctx.fail(path, f"{v:g} is too large: numbers that enter the dynamics are at"
                           f" most {MAX_MAGNITUDE:g} in size (SI units: m, kg, kg m^2, N;"
                           " angles in the file's angle_unit)")


# ---------------------------------------------------------------- unit slips
def _dh_entries(ctx: _Context, joints, keys=("a", "d")) -> list[tuple[tuple, float]]:
    """The lengths that place the joints: D-H ``keys``, or a URDF-style ``origin.xyz``."""
    out = []
    for j in joints:
        js = ctx.spec.joints[j]
        if js.dh is not None:
            out += [(("joints", j, "dh", k), getattr(js.dh, k)) for k in keys]
        else:
            xyz = js.origin.xyz if js.origin is not None else [0.0, 0.0, 0.0]
            out += [(("joints", j, "origin", "xyz", i), v) for i, v in enumerate(xyz)]
    return out


def _named(entries: list[tuple[tuple, float]], unit: str = "m") -> str:
    return ", ".join(f"{key_path(p)} = {v:g}{' ' + unit if unit else ''}" for p, v in entries)


def _length_hint(entries: list[tuple[tuple, float]]) -> str:
    big = sorted((e for e in entries if abs(e[1]) >= BIG_LENGTH), key=lambda e: -abs(e[1]))[:4]
    if not big:
        return ""
    v = big[0][1]
    return (f"{_named(big)} put it there; lengths are in m: for mm write e.g."
            f" '{v:g} mm' (or set units: {{length: mm}})")


def _check_reach(ctx: _Context, T: np.ndarray, order: list[str], joint_of: dict[str, str]) -> None:
    """A mechanism whose frames reach beyond MAX_REACH from the base is a unit slip (mm
    typed in a file in m): refused, naming the D-H lengths that put it there."""
    reach = np.linalg.norm(T[:, :3, 3], axis=1)
    far = int(np.argmax(reach))
    if reach[far] <= MAX_REACH:
        return
    entries = _dh_entries(ctx, [joint_of[x] for x in order[1:]])
    big = sorted(entries, key=lambda e: -abs(e[1]))
    hint = _length_hint(entries) or f"{_named(big[:3])} put it there"
    raise ctx.fail(big[0][0], f"the mechanism reaches {reach[far]:.4g} m from the base frame"
                   f" (link '{order[far]}' at zero joint angles), more than a robot can"
                   f" ({MAX_REACH:g} m): {hint}")


def _pitch_hint(ctx, parent, order, joint_of, j: int, k: int, path: tuple, contact) -> str:
    """The D-H lengths and contact coordinates of metres that place a gear pair's axes."""
    joints = []
    for link in (j, k):
        up, down = tree_path(parent, 0, link)
        joints += [joint_of[order[x + 1]] for x in up + down if joint_of[order[x + 1]] not in joints]
    entries = _dh_entries(ctx, joints) + [(path + ("contact", i), v) for i, v in enumerate(contact)]
    return _length_hint(entries)


def _angle_slips(ctx: _Context) -> list[tuple[tuple, float, str]]:
    """D-H angles (and pressure angles) that look written in the other angle unit: in a
    file in degrees, a fraction that is within 0.002 of a multiple of 15 degrees in radians
    (-1.5708 for -90); in a file in radians, a whole multiple of 15 beyond 2 pi (90 for
    pi/2). (path, value, what it likely meant)."""
    out = []
    deg = ctx.spec.angle_unit == "deg"
    items = [(("joints", j, "dh", k), getattr(js.dh, k)) for j, js in ctx.spec.joints.items()
             if js.dh is not None for k in ("alpha", "theta")]
    items += [(("joints", j, "origin", "rpy", i), v) for j, js in ctx.spec.joints.items()
              if js.origin is not None for i, v in enumerate(js.origin.rpy)]
    items += [(("gears", g, "pressure_angle"), gs.pressure_angle)
              for g, gs in (ctx.spec.gears or {}).items() if gs.pressure_angle is not None]
    step = np.pi / 12
    for path, v in items:
        if deg and v != round(v) and 0 < abs(v) <= 2 * np.pi + 0.01:
            k = round(v / step)
            if k != 0 and abs(v - k * step) < 2e-3:
                out.append((path, v, f"{k * 15:g} degrees written in radians"))
        elif not deg and abs(v) > 2 * np.pi + 1e-9 and v == round(v) and v % 15 == 0:
            out.append((path, v, f"{v:g} degrees ({np.deg2rad(v):.5g} rad)"))
    return out


def _angle_hint(ctx: _Context) -> str:
    slips = _angle_slips(ctx)
    if not slips:
        return ""
    unit = "degrees" if ctx.spec.angle_unit == "deg" else "radians"
    first = slips[0]
    fix = (f"write {first[1] * 180 / np.pi:.4g}, or '{first[1]:g} rad'" if unit == "degrees"
           else f"write {np.deg2rad(first[1]):.5g}, or '{first[1]:g} deg'")
    return ("likely cause: " + ", ".join(f"{key_path(p)} = {v:g} ({what}?)" for p, v, what in slips)
            + f" in a file whose angles are in {unit} (angle_unit: {ctx.spec.angle_unit}); {fix}")


# ---------------------------------------------------------------- structure
def _order_links(ctx: _Context) -> tuple[list[str], int, dict[str, str], dict[str, str]]:
    """Check the joint tree; return (link names in index order, n_primary,
    child -> joint name, child -> parent name)."""
    spec = ctx.spec
    names = list(spec.links)
    for key in ("base", "end_effector"):
        if getattr(spec, key) not in spec.links:
            raise ctx.fail((key,), f"'{getattr(spec, key)}' is not a link; links are: "
                           + ", ".join(names))
    joint_of: dict[str, str] = {}
    parent_of: dict[str, str] = {}
    for jname, joint in spec.joints.items():
        for end in ("parent", "child"):
            if getattr(joint, end) not in spec.links:
                raise ctx.fail(("joints", jname, end),
                               f"'{getattr(joint, end)}' is not a link; links are: "
                               + ", ".join(names))
        if joint.parent == joint.child:
            raise ctx.fail(("joints", jname, "child"), "a joint cannot join a link to itself")
        if joint.child == spec.base:
            raise ctx.fail(("joints", jname, "child"),
                           f"the base '{spec.base}' is fixed; it cannot be a joint's child")
        if joint.child in joint_of:
            raise ctx.fail(("joints", jname, "child"),
                           f"link '{joint.child}' is already the child of joint"
                           f" '{joint_of[joint.child]}'; every link has one parent joint"
                           " (closed loops are gear pairs, not joints)")
        joint_of[joint.child] = jname
        parent_of[joint.child] = joint.parent
    for name in names:
        if name != spec.base and name not in joint_of:
            raise ctx.fail(("links", name), f"link '{name}' is joined to nothing: add a joint"
                           f" with child '{name}', or remove the link")
    # cycles and the chain
    for name in names:
        seen, x = [], name
        while x != spec.base:
            if x in seen:
                raise ctx.fail(("joints", joint_of[x]), "the joints form a cycle ("
                               + " -> ".join(seen[seen.index(x):] + [x]) + "); joints must form a"
                               f" tree rooted at the base '{spec.base}'")
            seen.append(x)
            x = parent_of[x]
    chain = [spec.end_effector]
    while chain[-1] != spec.base:
        chain.append(parent_of[chain[-1]])
    chain.reverse()
    n = len(chain) - 1
    if n == 0:
        raise ctx.fail(("end_effector",), "the end effector must be a moving link")
    primary = set(chain)
    secondary = [x for x in names if x not in primary]
    for x in secondary:
        if parent_of[x] not in primary:
            raise ctx.fail(("joints", joint_of[x], "parent"),
                           f"secondary link '{x}' is carried by secondary link '{parent_of[x]}';"
                           " a secondary link must be pivoted on a link of the chain"
                           f" {' -> '.join(chain)}")
    return chain + secondary, n, joint_of, parent_of


# ---------------------------------------------------------------- mass properties
def _check_inertia(ctx: _Context, path: tuple, inertia: np.ndarray) -> None:
    scale = max(float(np.abs(inertia).max()), 1e-300)
    if np.abs(inertia - inertia.T).max() > 1e-12 * scale:
        raise ctx.fail(path, "the inertia tensor must be symmetric")
    ev = np.linalg.eigvalsh(inertia)
    tol = 1e-9 * scale
    if ev.min() < -tol:
        raise ctx.fail(path, f"the inertia tensor is not positive semi-definite (principal"
                       f" moments {', '.join(f'{v:.4g}' for v in ev)})")
    a, b, c = ev
    if a + b < c - tol or a + c < b - tol or b + c < a - tol:
        raise ctx.fail(path, "the principal moments of inertia"
                       f" {a:.4g}, {b:.4g}, {c:.4g} break the triangle inequality"
                       " (each must be at most the sum of the other two)")


def _mass_properties(ctx: _Context, order: list[str], n: int, to_internal: np.ndarray | None = None):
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
        _check_inertia(ctx, path, inertia[i])
        if i > n and np.hypot(com[i, 0], com[i, 1]) > 1e-9:
            raise ctx.fail(("links", name, "com"), f"secondary link '{name}' must have its"
                           " centre of mass on its axis: com = [0, 0, z]")
    payload = spec.payload
    if payload is not None and payload.mass > 0 or (payload is not None and
                                                     any(payload.inertia.matrix()[k][k] for k in range(3))):
        ip = np.array(payload.inertia.matrix())
        _check_inertia(ctx, ("payload", "inertia"), ip)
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


# ---------------------------------------------------------------- kinematic constants
def _frames(ctx: _Context, order: list[str], n: int, joint_of: dict[str, str]):
    spec = ctx.spec
    L = len(order)
    theta_offset = np.zeros(L)
    rx = np.tile(np.eye(3), (L, 1, 1))
    p_child = np.zeros((L, 3))
    fixed_rot = np.tile(np.eye(3), (L, 1, 1))
    fixed_origin = np.zeros((L, 3))
    for i in range(1, L):
        dh = spec.joints[joint_of[order[i]]].dh
        a, alpha, d, theta = dh.a, dh.alpha * ctx.to_rad, dh.d, dh.theta * ctx.to_rad
        if i <= n:
            theta_offset[i] = theta
            rx[i] = rot_x(alpha)
            p_child[i] = dh_origin_in_child(a, alpha, d)
        else:
            T = dh_transform(a, alpha, d, theta)
            fixed_rot[i], fixed_origin[i] = T[:3, :3], T[:3, 3]
    return theta_offset, rx, p_child, fixed_rot, fixed_origin


def _joint_split(ctx: _Context, jname: str, primary: bool) -> tuple[np.ndarray, np.ndarray]:
    """(P, F) of a joint: U_child(q) = U_parent P Rz(q) F, where P places the joint's raw
    frame (z along the axis, x the child frame's x made perpendicular to it) in the
    parent's file frame and F is the child's file frame in that raw frame (4x4 each)."""
    joint = ctx.spec.joints[jname]
    if joint.dh is not None:
        dh = joint.dh
        a, alpha, d, theta = dh.a, dh.alpha * ctx.to_rad, dh.d, dh.theta * ctx.to_rad
        if primary:
            return homogeneous(rot_z(theta), np.zeros(3)), dh_transform(a, alpha, d, 0.0)
        return dh_transform(a, alpha, d, theta), np.eye(4)
    xyz = np.array(joint.origin.xyz if joint.origin else [0.0] * 3, dtype=float)
    rpy = np.array(joint.origin.rpy if joint.origin else [0.0] * 3, dtype=float) * ctx.to_rad
    K = axis_frame(np.array(joint.axis, dtype=float))
    return homogeneous(rpy_matrix(rpy), xyz) @ homogeneous(K, np.zeros(3)), homogeneous(K.T, np.zeros(3))


def _frames_general(ctx: _Context, order: list[str], n: int, joint_of: dict[str, str],
                    parent_of: dict[str, str]):
    """Internal D-H-like frames N_i = U_i E_i for a file with joints placed by origin and
    axis (docs/formats.md, "Joint frames"): N_i has its z along the next primary joint's
    axis, its origin on it and its x along joint i's frame x (perpendicular to joint i's
    axis and to the next one's: their common normal, or the child frame's x made
    perpendicular to the axis where the two are parallel). Returns the kinematic
    constants of :func:`_frames`, E (L, 4, 4) and the distance of each joint's bearing
    centre along its axis from the internal origin it turns about (L-1,)."""
    L = len(order)
    index = {name: i for i, name in enumerate(order)}
    split = {i: _joint_split(ctx, joint_of[order[i]], i <= n) for i in range(1, L)}
    # joint frame x of each primary joint, as the angle beta about its raw z
    beta = np.zeros(L)
    for i in range(1, n + 1):
        P, F = split[i]
        x0 = F[:3, :3] @ np.array([1.0, 0.0, 0.0])
        x0 = x0 - x0[2] * np.array([0.0, 0.0, 1.0])
        if np.linalg.norm(x0) < 1e-6:
            x0 = F[:3, :3] @ np.array([0.0, 1.0, 0.0])
            x0[2] = 0.0
        x0 /= np.linalg.norm(x0)
        x = x0
        if i < n:
            nxt = F[:3, :3] @ split[i + 1][0][:3, 2]          # next axis, raw-frame coords
            c = np.cross([0.0, 0.0, 1.0], nxt)
            if np.linalg.norm(c) > 1e-9:
                c /= np.linalg.norm(c)
                x = c if np.dot(c, x0) >= 0 else -c
        beta[i] = np.arctan2(x[1], x[0])
    E = np.tile(np.eye(4), (L, 1, 1))
    # base: z along joint 1's axis, origin on it nearest the file's base origin (so the
    # two coincide when the axis passes through it), x the base's x made perpendicular
    P1 = split[1][0]
    z1, p1 = P1[:3, 2], P1[:3, 3]
    E[0] = homogeneous(axis_frame(z1), p1 - np.dot(p1, z1) * z1)
    for i in range(1, n):
        P, F = split[i]
        x_in_child = F[:3, :3].T @ np.array([np.cos(beta[i]), np.sin(beta[i]), 0.0])
        Pn = split[i + 1][0]
        E[i] = homogeneous(axis_frame(Pn[:3, 2], x_in_child), Pn[:3, 3])
    # end effector: its file frame, whose x must be joint n's frame x
    P, F = split[n]
    x_n = F[:3, :3].T @ np.array([np.cos(beta[n]), np.sin(beta[n]), 0.0])
    if abs(x_n[0] - 1.0) > 1e-9:
        jname = joint_of[order[n]]
        raise ctx.fail(("joints", jname, "axis"), f"the end effector '{order[n]}' must have"
                       " its x axis perpendicular to its joint's axis (its frame carries the"
                       " payload and the loads, and the joint frame's x is taken from it):"
                       " turn the frame with the joint's origin rpy")
    for i in range(n + 1, L):
        E[i] = inverse_transform(split[i][1])
    theta_offset = np.zeros(L)
    rx = np.tile(np.eye(3), (L, 1, 1))
    p_child = np.zeros((L, 3))
    fixed_rot = np.tile(np.eye(3), (L, 1, 1))
    fixed_origin = np.zeros((L, 3))
    shift = np.zeros(L)
    for i in range(1, n + 1):
        P, F = split[i]
        # joint frame i at zero angle in N_{i-1}: a turn about z and a shift along it (the
        # bearing centre, the joint's origin, sits that far along the axis from o_{i-1})
        Z = inverse_transform(E[i - 1]) @ P @ homogeneous(rot_z(beta[i]), np.zeros(3))
        theta_offset[i] = np.arctan2(Z[1, 0], Z[0, 0])
        shift[i] = Z[2, 3]
        assert np.allclose(Z, homogeneous(rot_z(theta_offset[i]), [0.0, 0.0, shift[i]]), atol=1e-9)
        C = homogeneous(np.eye(3), [0.0, 0.0, shift[i]]) @ homogeneous(rot_z(-beta[i]), np.zeros(3)) @ F @ E[i]
        rx[i] = C[:3, :3]
        p_child[i] = C[:3, :3].T @ C[:3, 3]
    for i in range(n + 1, L):
        X = inverse_transform(E[index[parent_of[order[i]]]]) @ split[i][0]
        fixed_rot[i], fixed_origin[i] = X[:3, :3], X[:3, 3]
    return (theta_offset, rx, p_child, fixed_rot, fixed_origin), E, shift[1:]


def _reference_pose(parent, n, theta_offset, rx, p_child, fixed_rot, fixed_origin):
    """World transforms (L, 4, 4) of every link frame with all joint variables zero."""
    L = len(parent)
    T = np.tile(np.eye(4), (L, 1, 1))
    for i in range(1, L):
        rel = np.eye(4)
        if i <= n:
            R = dh_rotation(theta_offset[i], 0.0) @ rx[i]
            rel[:3, :3], rel[:3, 3] = R, R @ p_child[i]
        else:
            rel[:3, :3], rel[:3, 3] = fixed_rot[i], fixed_origin[i]
        T[i] = T[parent[i]] @ rel
    return T


def _joint_lines(T: np.ndarray, parent: np.ndarray, n: int) -> list[Line3]:
    """World axis lines of every joint at the reference pose: a primary joint turns about
    its parent frame's z through its origin; a secondary one about its own frame's z."""
    out = []
    for i in range(1, len(parent)):
        F = T[parent[i]] if i <= n else T[i]
        out.append(Line3(F[:3, 3].copy(), F[:3, 2].copy()))
    return out


# ---------------------------------------------------------------- gears
def _gear_axis(ctx, path, parent, labels, joint_lines, carrier: int, link: int,
               order: list[str]) -> tuple[Line3, dict[int, float]]:
    """The gear axis of ``link`` in a pair carried by ``carrier`` (coaxial condition), and
    the ±1 coefficients of the joint rates giving its rotation relative to the carrier."""
    up, down = tree_path(parent, carrier, link)
    joints = up + down
    if not joints:
        raise ctx.fail(path, f"the carrier '{order[carrier]}' is the gear's own link; the"
                       " carrier is the link in which the contact point (and both gear axes)"
                       " are fixed, and both gears must turn relative to it")
    own = link - 1 if (link - 1) in down else up[-1]
    axis = joint_lines[own]
    for j in joints:
        if labels[j] != labels[own]:
            jname = next(name for name, js in ctx.spec.joints.items() if js.child == order[j + 1])
            raise ctx.fail(path, f"the axis of '{order[link]}' is not fixed in the carrier"
                           f" '{order[carrier]}': joint '{jname}' on the path between them"
                           " turns about another axis (coaxial condition); pick the link that"
                           " holds both gear axes as the carrier")
    coefs: dict[int, float] = {}
    for j in down:
        coefs[j] = coefs.get(j, 0.0) + float(np.sign(np.dot(joint_lines[j].direction, axis.direction)))
    for j in up:
        coefs[j] = coefs.get(j, 0.0) - float(np.sign(np.dot(joint_lines[j].direction, axis.direction)))
    return axis, coefs


def _gears(ctx, order, parent, labels, joint_lines, T, scale, joint_of=None, warnings=None,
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
        axis_j, rel_j = _gear_axis(ctx, base + ("carrier",), parent, labels, joint_lines, c, j, order)
        axis_k, rel_k = _gear_axis(ctx, base + ("carrier",), parent, labels, joint_lines, c, k, order)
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
            hint = (_pitch_hint(ctx, parent, order, joint_of, j, k, base, gear.contact)
                    if joint_of is not None and radius > BIG_PITCH_RADIUS else "")
            raise ctx.fail(base + (exc.key,), str(exc) + (f"; a pitch radius of {radius:.4g} m:"
                                                           f" {hint}" if hint else "")) from None
        if warnings is not None and joint_of is not None and max(g.radius_j, g.radius_k) > BIG_PITCH_RADIUS:
            hint = _pitch_hint(ctx, parent, order, joint_of, j, k, base, gear.contact)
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
        rotation_j=_rows([r[0] for r in rows], len(parent) - 1),
        rotation_k=_rows([r[1] for r in rows], len(parent) - 1),
        radial_coef=-s * tanphi * np.cos(cone_j), axial_coef=delta * tanphi * np.sin(cone_j))
    return gs, rows, point, frame


def _rows(coefs: list[dict[int, float]], n_joints: int) -> np.ndarray:
    out = np.zeros((len(coefs), n_joints))
    for u, c in enumerate(coefs):
        for j, v in c.items():
            out[u, j] += v
    return out


# ---------------------------------------------------------------- B, G, A
def _null_names(M: np.ndarray, names: list[str]) -> str:
    _, _, vt = np.linalg.svd(M)
    v = vt[-1]
    return ", ".join(names[i] for i in np.nonzero(np.abs(v) > 1e-6 * np.abs(v).max())[0])


def _dependent_pairs(C: np.ndarray, actuator_joint: np.ndarray, names) -> list[str]:
    """Gear pairs whose rows are dependent on the motion no motor sees: with the actuated
    joints held, [C; E] x = 0 has a solution x (E selects the actuated joints); the pairs
    whose rows involve the joints x turns are the ones that fail to fix it (their rows,
    restricted to those joints, are linearly dependent)."""
    E = np.zeros((len(actuator_joint), C.shape[1]))
    E[np.arange(len(actuator_joint)), actuator_joint] = 1.0
    M = np.vstack([C, E])
    if C.shape[0] == 0:
        return []
    _, _, vt = np.linalg.svd(M)
    x = vt[-1]
    moving = np.abs(x) > 1e-6 * np.abs(x).max()
    rows = np.abs(C[:, moving]).max(axis=1) > 1e-9 if moving.any() else np.zeros(len(C), bool)
    return [names[i] for i in np.nonzero(rows)[0]]


def _structure(ctx, n, order, joint_names, gs, rows, actuator_joint, actuator_names):
    J = len(joint_names)
    s = J - n
    m = gs.count
    C = np.zeros((m, J))
    for u, (rel_j, rel_k) in enumerate(rows):
        for jn, c in rel_k.items():
            C[u, jn] += c
        for jn, c in rel_j.items():
            C[u, jn] -= gs.ratio[u] * c
    secondary = list(order[n + 1:])
    if m != s:
        what = "fewer" if m < s else "more"
        raise ctx.fail(("gears",), f"{m} gear pairs for {s} secondary links: every secondary"
                       " link's rotation must follow from the primary joints through exactly"
                       f" one gear pair per secondary link ({what} pairs than secondary links"
                       f" {', '.join(secondary) or '(none)'})")
    Cq, Ct = C[:, n:], C[:, :n]
    if s and np.linalg.cond(Cq) > SINGULAR_COND:
        raise ctx.fail(("gears",), "the gear pairs do not determine the rotation of secondary"
                       f" link(s) {_null_names(Cq, secondary)} from the primary joints")
    B = -np.linalg.solve(Cq, Ct) if s else np.zeros((0, n))
    G = np.vstack([np.eye(n), B])
    A = G[actuator_joint, :].T.copy()
    warnings = []
    cond = np.linalg.cond(A)
    if not np.isfinite(cond) or cond > SINGULAR_COND:
        undriven = _null_names(A.T, list(joint_names[:n]))
        pairs = _dependent_pairs(C, actuator_joint, gs.names)
        cause = (f"; the rows of gear pairs {', '.join(pairs)} are dependent: a contact point"
                 " on the wrong side of its axes (both contact points of a differential on the"
                 " same side) is the usual cause; check their contact points, else"
                 if pairs else ";")
        raise ctx.fail(("actuators",), f"the structure matrix is singular: no actuator drives"
                       f" primary joint(s) {undriven} independently (a motion of them moves no"
                       f" motor){cause} move or add an actuator")
    if cond > WARN_COND:
        warnings.append(f"the structure matrix is nearly singular (condition number {cond:.3g})")
    return B, G, A, warnings


# ---------------------------------------------------------------- main
def compile_mechanism(spec: MechanismSpec, lines: LineMap | None = None,
                      file: str | None = None) -> Mechanism:
    """Check the loader rules and compile a validated spec into a :class:`Mechanism`."""
    try:
        return _compile(spec, lines, file)
    except MechanismError as exc:
        # a geometric or structural rule broken by an angle in the other unit: say so
        hint = (_angle_hint(_Context(spec, lines, file))
                if (exc.key or "").startswith(("gears", "actuators")) else "")
        if not hint:
            raise
        raise MechanismError(f"{exc.message}; {hint}", file=exc.file, key=exc.key,
                             line=exc.line) from None


def _compile(spec: MechanismSpec, lines: LineMap | None, file: str | None) -> Mechanism:
    ctx = _Context(spec, lines, file)
    _check_magnitudes(ctx)
    order, n, joint_of, parent_of = _order_links(ctx)
    index = {name: i for i, name in enumerate(order)}
    L = len(order)
    parent = np.array([-1] + [index[parent_of[x]] for x in order[1:]], dtype=int)
    joint_names = tuple(joint_of[x] for x in order[1:])
    if any(j.urdf_form for j in spec.joints.values()):
        consts, to_internal, bearing_shift = _frames_general(ctx, order, n, joint_of, parent_of)
    else:
        consts, to_internal, bearing_shift = _frames(ctx, order, n, joint_of), None, 0.0
    theta_offset, rx, p_child, fixed_rot, fixed_origin = consts
    mass, com, inertia = _mass_properties(ctx, order, n, to_internal)
    gravity = np.array(spec.gravity, dtype=float)
    if to_internal is not None:
        gravity = to_internal[0][:3, :3].T @ gravity
    T = _reference_pose(parent, n, theta_offset, rx, p_child, fixed_rot, fixed_origin)
    _check_reach(ctx, T, order, joint_of)
    scale = max(1.0, float(np.abs(T[:, :3, 3]).max()))
    jlines = _joint_lines(T, parent, n)
    labels = axis_labels(jlines, list(parent[1:]), list(range(1, L)), 1e-9 * scale)

    # actuators
    n_act = len(spec.actuators)
    act_names = tuple(spec.actuators)
    act_joint = []
    used: dict[str, str] = {}
    for aname, act in spec.actuators.items():
        if act.joint not in spec.joints:
            raise ctx.fail(("actuators", aname, "joint"), f"'{act.joint}' is not a joint;"
                           " joints are: " + ", ".join(spec.joints))
        if act.joint in used:
            raise ctx.fail(("actuators", aname, "joint"), f"joint '{act.joint}' is already"
                           f" driven by actuator '{used[act.joint]}'")
        used[act.joint] = aname
        act_joint.append(joint_names.index(act.joint))
    if n_act != n:
        raise ctx.fail(("actuators",), f"{n_act} actuators for {n} primary joints"
                       f" ({', '.join(joint_names[:n])}): a proper geared robotic mechanism"
                       " has one actuator per primary joint")
    act_joint = np.array(act_joint, dtype=int)

    big_gears: list[str] = []
    gs, rows, mesh_points, mesh_frames = _gears(ctx, order, parent, labels, jlines, T, scale,
                                                joint_of, big_gears, to_internal)
    B, G, A, warnings = _structure(ctx, n, order, joint_names, gs, rows, act_joint, act_names)
    warnings += big_gears
    slip = _angle_hint(ctx)
    if slip:
        warnings.append(slip.replace("likely cause: ", "an angle may be in the wrong unit: ", 1))
    for u in range(gs.count):
        r = min(gs.radius_j[u], gs.radius_k[u])
        if r < 1e-3:
            warnings.append(f"gear pair {gs.names[u]} has a pitch radius of {r * 1e3:.3g} mm")

    mesh_links = np.column_stack([gs.link_j, gs.link_k]).reshape(-1, 2)
    K = so.step1_matrix(parent, jlines, mesh_links, mesh_points, mesh_frames, act_joint, scale)
    cond_k = np.linalg.cond(K)
    if not np.isfinite(cond_k) or cond_k > SINGULAR_COND:
        raise ctx.fail(("gears",), "the torque-transmission equations are singular")
    if cond_k > WARN_COND:
        warnings.append("the torque-transmission equations (step 1) are nearly singular"
                        f" (condition number {cond_k:.3g})")
    cond, match = so.block_decomposition(K)
    lines_ = so.transmission_lines(n, tuple(order), mesh_links, gs.names, act_names, act_joint,
                                   A, joint_names)
    keys = so.line_positions(lines_, tuple(order))
    eq_names = list(order[1:])
    blocks_order, block_keys = so.ordered_blocks(cond, eq_names, keys, n)
    blocks = so.solve_blocks(K, blocks_order, match)
    groups = so.solve_groups(blocks_order, block_keys, eq_names)

    # symbolic structure matrix (display), checked against the numbers
    sym = symbolic_structure(n, rows, act_joint)
    if sym is not None:
        values = np.array([[evaluate(p, gs.ratio) for p in col] for col in sym]).T
        if not np.allclose(values, A, rtol=1e-9, atol=1e-12):
            sym = None
    structure_symbolic = (tuple(tuple(render(sym[a][i], gs.names) for a in range(n_act))
                                for i in range(n)) if sym is not None else
                          tuple(tuple(f"{A[i, a]:.6g}" for a in range(n_act)) for i in range(n)))
    circuits = []
    for u in range(gs.count):
        up_j, down_j = tree_path(parent, gs.carrier[u], gs.link_j[u])
        up_k, down_k = tree_path(parent, gs.carrier[u], gs.link_k[u])
        circuits.append(tuple(dict.fromkeys(joint_names[x] for x in
                                            up_j[::-1] + down_j + up_k[::-1] + down_k)))
    role = tuple("base" if i == 0 else "primary" if i <= n else "secondary" for i in range(L))
    topo = Topology(axis_label=tuple(label_name(x) for x in labels),
                    canonical_parent=tuple(canonical_parents(parent, labels, n)), role=role,
                    lines=lines_, pseudo_triangular=set(l.level for l in lines_) == set(range(1, n + 1)),
                    solve_groups=groups, structure_symbolic=structure_symbolic,
                    circuits=tuple(circuits))
    load = spec.load
    bearing = np.array([(spec.joints[j].bearing.offset if spec.joints[j].bearing else 0.0)
                        for j in joint_names]) + bearing_shift
    mech = Mechanism(
        name=spec.name, description=spec.description, source=file,
        gravity=gravity, link_names=tuple(order),
        joint_names=joint_names, n_primary=n, parent=parent, theta_offset=theta_offset,
        rot_x_alpha=rx, p_in_child=p_child, fixed_rot=fixed_rot, fixed_origin=fixed_origin,
        mass=mass, com_in_link=com, inertia_in_link=inertia, bearing_offset=bearing,
        actuator_names=act_names, actuator_joint=act_joint, gears=gs, B=B, G=G, A=A,
        step1_matrix=K, step1_blocks=blocks,
        load_force=np.array(load.force if load else [0.0] * 3, dtype=float),
        load_moment=np.array(load.moment if load else [0.0] * 3, dtype=float),
        load_point=np.array(load.point if load else [0.0] * 3, dtype=float),
        topology=topo, warnings=tuple(warnings), spec=spec, frame_in_file=to_internal,
        friction=build_friction(spec, joint_names, act_names, gs, ctx.fail))   # friction hook
    _freeze(mech)
    return mech


def _freeze(obj) -> None:
    """Make every numpy array reachable from the model read-only."""
    from dataclasses import fields, is_dataclass
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
        elif is_dataclass(v):
            _freeze(v)
        elif isinstance(v, tuple):
            for item in v:
                if is_dataclass(item):
                    _freeze(item)
                elif isinstance(item, np.ndarray):
                    item.setflags(write=False)
