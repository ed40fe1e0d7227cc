"""Resolve the compiled sizing part of a mechanism (``Mechanism.sizing``,
:mod:`grmtool.model.sizing_part`) into per-part settings, each value with where it came
from (the file, or a default), and check what the schema cannot (angles in the file's
unit). Errors name the file, key and line like the loader's."""
from __future__ import annotations

import math

from ..errors import MechanismError
from ..model.sizing_part import KeyRef, SizingDefaults, SizingPart
from .bearings import AC_ANGLE, BearingSettings
from .gears import GearSettings
from .materials import resolve


def _fail(part: SizingPart, where: KeyRef, message: str) -> MechanismError:
    return MechanismError(message, file=part.file, key=where.key or None, line=where.line)


def defaults(part: SizingPart) -> tuple[SizingDefaults, dict[str, str]]:
    """The ``sizing`` defaults and, per key, "file" or "default"."""
    s = part.defaults
    return s, {k: ("file: sizing" if k in s.given else "default") for k in SizingDefaults.keys()}


def gear_settings(part: SizingPart, name: str, idler: tuple[bool, bool]) -> GearSettings:
    s, src = defaults(part)
    g = part.gear(name)
    f = g.factors
    fset = f.given if f is not None else frozenset()
    sources = {k: src[k] for k in ("bending_safety", "contact_safety", "bending_exponent",
                                   "contact_exponent", "life_hours", "reversal_threshold",
                                   "reliability", "quality", "finish", "mounting")}
    here = f"file: gears.{name}"

    def pick(key, own, default):
        if own is not None:
            sources[key] = here
            return own
        return default

    quality = pick("quality", g.quality, s.quality)
    finish = pick("finish", g.finish, s.finish)
    mounting = pick("mounting", f.mounting if f else None, s.mounting)
    reliability = pick("reliability", f.reliability if f else None, s.reliability)
    kw = {}
    for key in ("overload", "load_distribution", "crowned", "centred", "rim_thickness",
                "geometry", "temperature", "surface"):
        if f is not None and key in fset:
            sources[key] = here + ".factors"
            kw[key] = getattr(f, key)
    return GearSettings(quality=quality, finish=finish, mounting=mounting,
                        reliability=reliability, bending_safety=s.bending_safety,
                        contact_safety=s.contact_safety, bending_exponent=s.bending_exponent,
                        contact_exponent=s.contact_exponent, life_hours=s.life_hours,
                        reversal_threshold=s.reversal_threshold, idler=idler, sources=sources,
                        **kw)


def gear_materials(part: SizingPart, name: str):
    g = part.gear(name)
    mj = resolve(g.material) if g.material is not None else None
    mk = resolve(g.material_k) if g.material_k is not None else mj
    return mj, mk


def bearing_settings(part: SizingPart, joint: str) -> BearingSettings:
    s, src = defaults(part)
    b = part.bearing(joint)
    sources = {"life_hours": src["life_hours"], "static_safety": src["static_safety"]}
    life = s.life_hours
    s0 = s.static_safety
    if b is not None and b.life_hours is not None:
        life, sources["life_hours"] = b.life_hours, f"file: joints.{joint}.bearing"
    if b is not None and b.static_safety is not None:
        s0, sources["static_safety"] = b.static_safety, f"file: joints.{joint}.bearing"
    return BearingSettings(life_hours=life, static_safety=s0, sources=sources)


def check(part: SizingPart) -> None:
    """Rules of the sizing keys that need the file's angle unit (the contact angles,
    held in rad, are checked in degrees)."""
    for b in part.bearings:
        placed = list(b.pair or []) + ([b.single] if b.single is not None else [])
        for rb in placed:
            if rb.type == "angular-contact":
                deg = math.degrees(rb.angle)
                if not AC_ANGLE[0] - 1e-9 <= deg <= AC_ANGLE[-1] + 1e-9:
                    raise _fail(part, rb.angle_at, f"the contact angle of an angular contact"
                                f" bearing must be 20-45 degrees (ISO 281 Table 3), got"
                                f" {deg:.4g} degrees")
            if rb.type == "tapered-roller":
                deg = math.degrees(rb.angle)
                if not 0.0 < deg < 45.0:
                    raise _fail(part, rb.angle_at, "the contact angle of a tapered roller"
                                f" bearing must be between 0 and 45 degrees, got {deg:.4g}"
                                " degrees")


#: A motor ``max_speed`` above this (rad/s, about 19 100 rpm) is doubted out loud: it is
#: what a number written in rpm looks like (3000 rpm read as rad/s is 28 600 rpm).
MAX_PLAUSIBLE_MOTOR_SPEED = 2000.0


def speed_doubt(max_speed: float | None) -> str | None:
    """The warning for a motor speed limit that looks like rpm, or None."""
    if max_speed is None or max_speed <= MAX_PLAUSIBLE_MOTOR_SPEED:
        return None
    return (f"{max_speed:g} rad/s ({max_speed * 30.0 / math.pi:.0f} rpm) is faster than a robot"
            f" motor turns (above {MAX_PLAUSIBLE_MOTOR_SPEED:g} rad/s ="
            f" {MAX_PLAUSIBLE_MOTOR_SPEED * 30.0 / math.pi:.0f} rpm): was it given in rpm?"
            f" max_speed is in rad/s ({max_speed:g} rpm = {max_speed * math.pi / 30.0:.4g} rad/s)")


#: A given module may differ from the one the geometry implies by this much (relative)
#: before it is an error (1 %-5 % is a warning in the report).
MODULE_TOLERANCE = 0.05
#: A face width above this many modules is an error (3-5 circular pitches, about 9-16
#: modules, is usual; 10 outer modules is the bevel limit).
MAX_FACE_WIDTH_MODULES = 50.0


def _factor_hint(factor: float, what: str, value: float) -> str:
    """The likely unit slip behind a factor between a given and an implied value."""
    for f, hint in ((1000.0, f"the {what} looks like it is in mm: lengths in this file are"
                             f" in m ({value:g} mm is {value / 1000.0:g} m)"),
                    (1e-3, "the geometry (dh, contact) looks like it is in mm while the"
                           f" {what} is in m"),
                    (180.0 / math.pi, "a factor of 57.3 = 180/π: an angle in degrees read as"
                                      " radians (check angle_unit and the dh angles) moves the"
                                      " contact point, and so the pitch radius"),
                    (math.pi / 180.0, "a factor of 1/57.3 = π/180: an angle in radians read as"
                                      " degrees (check angle_unit and the dh angles) moves the"
                                      " contact point, and so the pitch radius")):
        if abs(math.log(factor / f)) < math.log(1.25):
            return "; " + hint
    return ""


def check_gears(mech) -> None:
    """A given ``module`` that disagrees with the pitch radius and teeth by more than
    :data:`MODULE_TOLERANCE`, or a ``face_width`` above :data:`MAX_FACE_WIDTH_MODULES`
    modules, is an error naming the key (and mm or degrees when the factor says so).

    A bevel pair's module is its outer module: the mean module the model gives times
    (R_m + b/2)/R_m, or without a face width anything from 1 to 1.2 times the mean."""
    gs = mech.gears
    part = mech.sizing
    for u, name in enumerate(gs.names):
        g = part.gear(name)
        if g.module is None and g.face_width is None:
            continue
        z = int(gs.teeth[u, 0])
        r = float(gs.radius_j[u])
        m_mean = 2.0 * r / z
        bevel = gs.kind[u] == "bevel"
        if bevel:
            r_m = r / math.sin(float(gs.cone_j[u]))
            lo = hi = m_mean * (1.0 + g.face_width / (2.0 * r_m)) if g.face_width else None
            if lo is None:
                lo, hi = m_mean, 1.2 * m_mean
        else:
            lo = hi = m_mean
        if g.module is not None:
            factor = g.module / (lo if g.module < lo else hi)
            if abs(factor - 1.0) > MODULE_TOLERANCE:
                implied = (f"{lo:.4g} m" if lo == hi else f"{lo:.4g}-{hi:.4g} m")
                raise _fail(part, g.module_at,
                            f"{g.module:g} m differs from the {'outer module ' if bevel else ''}"
                            f"{implied} that the pitch radius {r:.4g} m and {z} teeth give"
                            f" (factor {factor:.4g}){_factor_hint(factor, 'module', g.module)}")
        if g.face_width is not None:
            m = g.module if g.module is not None else m_mean
            ratio = g.face_width / m
            if ratio > MAX_FACE_WIDTH_MODULES:
                hint = (f"; the face width looks like it is in mm: lengths in this file are in"
                        f" m ({g.face_width:g} mm is {g.face_width / 1000.0:g} m)"
                        if ratio > 1000.0 else "")
                raise _fail(part, g.face_width_at,
                            f"{g.face_width:g} m is {ratio:.4g} modules ({m:.4g} m); a face"
                            f" width is at most {MAX_FACE_WIDTH_MODULES:g} modules (3-5"
                            f" circular pitches, 9-16 modules, is usual){hint}")
