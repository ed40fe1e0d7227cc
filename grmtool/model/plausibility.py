"""Plausibility checks of a mechanism file: numbers too large to enter the dynamics, a
reach or a gear no robot has (a unit slip: mm typed in a file in m, named with the entries
that caused it), angles that look written in the other unit, inertia tensors that no body
has.
"""
from __future__ import annotations

import numpy as np

from ..schema import key_path
from .context import CompileContext
from .topology import tree_path

MAX_MAGNITUDE = 1e9     # of a number that enters the dynamics (SI): larger is a typo or a unit
MAX_REACH = 10.0        # m: no robot reaches further from its base frame; beyond, a unit slip
BIG_PITCH_RADIUS = 1.0  # m: a gear this large in a robot is a unit slip, named with its entries
BIG_LENGTH = 0.5        # m: D-H lengths this large are named as the likely cause of the two



# ---------------------------------------------------------------- magnitudes
def check_magnitudes(ctx: CompileContext) -> None:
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
def dh_entries(ctx: CompileContext, joints, keys=("a", "d")) -> list[tuple[tuple, float]]:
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


def named_entries(entries: list[tuple[tuple, float]], unit: str = "m") -> str:
    return ", ".join(f"{key_path(p)} = {v:g}{' ' + unit if unit else ''}" for p, v in entries)


def length_hint(entries: list[tuple[tuple, float]]) -> str:
    big = sorted((e for e in entries if abs(e[1]) >= BIG_LENGTH), key=lambda e: -abs(e[1]))[:4]
    if not big:
        return ""
    v = big[0][1]
    return (f"{named_entries(big)} put it there; lengths are in m: for mm write e.g."
            f" '{v:g} mm' (or set units: {{length: mm}})")


def check_reach(ctx: CompileContext, T: np.ndarray, order: list[str], joint_of: dict[str, str]) -> None:
    """A mechanism whose frames reach beyond MAX_REACH from the base is a unit slip (mm
    typed in a file in m): refused, naming the D-H lengths that put it there."""
    reach = np.linalg.norm(T[:, :3, 3], axis=1)
    far = int(np.argmax(reach))
    if reach[far] <= MAX_REACH:
        return
    entries = dh_entries(ctx, [joint_of[x] for x in order[1:]])
    big = sorted(entries, key=lambda e: -abs(e[1]))
    hint = length_hint(entries) or f"{named_entries(big[:3])} put it there"
    raise ctx.fail(big[0][0], f"the mechanism reaches {reach[far]:.4g} m from the base frame"
                   f" (link '{order[far]}' at zero joint angles), more than a robot can"
                   f" ({MAX_REACH:g} m): {hint}")


def pitch_hint(ctx, parent, order, joint_of, j: int, k: int, path: tuple, contact) -> str:
    """The D-H lengths and contact coordinates of metres that place a gear pair's axes."""
    joints = []
    for link in (j, k):
        up, down = tree_path(parent, 0, link)
        joints += [joint_of[order[x + 1]] for x in up + down if joint_of[order[x + 1]] not in joints]
    entries = dh_entries(ctx, joints) + [(path + ("contact", i), v) for i, v in enumerate(contact)]
    return length_hint(entries)


def angle_slips(ctx: CompileContext) -> list[tuple[tuple, float, str]]:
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


def angle_hint(ctx: CompileContext) -> str:
    slips = angle_slips(ctx)
    if not slips:
        return ""
    unit = "degrees" if ctx.spec.angle_unit == "deg" else "radians"
    first = slips[0]
    fix = (f"write {first[1] * 180 / np.pi:.4g}, or '{first[1]:g} rad'" if unit == "degrees"
           else f"write {np.deg2rad(first[1]):.5g}, or '{first[1]:g} deg'")
    return ("likely cause: " + ", ".join(f"{key_path(p)} = {v:g} ({what}?)" for p, v, what in slips)
            + f" in a file whose angles are in {unit} (angle_unit: {ctx.spec.angle_unit}); {fix}")


# ---------------------------------------------------------------- inertia
def check_inertia(ctx: CompileContext, path: tuple, inertia: np.ndarray) -> None:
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
