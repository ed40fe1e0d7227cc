"""The compiled sizing part of a :class:`~grmtool.model.mechanism.Mechanism`: the
mechanism file's sizing keys (docs/sizing.md) as frozen dataclasses, built once from the
validated schema by :func:`build_sizing_part` (called by ``compile_mechanism``).

Everything ``grmtool report`` and the sweep's ``sizing`` metric need is here, so that no
module below the schema reads the schema. Values are as given in the file (``None`` where
a key is left out; the sizing code applies its documented defaults and says where each
value came from), in SI: lengths m, forces N, stresses Pa, times h (``life_hours``),
angles rad (a bearing's contact angle, converted from the file's ``angle_unit``).
A key that a later check may reject carries a :class:`KeyRef` (its key path and line),
so that the error names the file, key and line like the loader's.

Adding a block (docs/architecture.md "How to add a sizing method"): a small frozen
dataclass whose field names are the schema model's, built with :func:`copy_fields` in
:func:`build_sizing_part`, and a field on :class:`SizingPart`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

if TYPE_CHECKING:        # the builder reads the schema; the dataclasses need none of it
    from ..schema import LineMap, MechanismSpec


@dataclass(frozen=True)
class KeyRef:
    """Where a key is in the mechanism file: ``gears.g1.module`` and its 1-based line."""

    key: str
    line: int | None


@dataclass(frozen=True)
class MaterialPart:
    """A gear material as given: a ``preset`` (with ``hardness`` HB and AGMA ``grade``)
    and/or explicit allowables and elastic constants (Pa); resolved by
    :func:`grmtool.sizing.materials.resolve`."""

    preset: str | None
    hardness: float | None
    grade: int
    bending_allowable: float | None
    contact_allowable: float | None
    elastic_modulus: float | None
    poisson: float | None


@dataclass(frozen=True)
class GearFactorsPart:
    """The AGMA factor overrides of a pair as given; ``given``: the keys the file sets."""

    overload: float
    load_distribution: float | None
    mounting: str | None
    crowned: bool
    centred: bool
    rim_thickness: float
    geometry: tuple[float, float] | None
    reliability: float | None
    temperature: float
    surface: float
    given: frozenset[str]


@dataclass(frozen=True)
class GearPart:
    """One gear pair's sizing keys (module m, the outer module of a bevel pair; face
    width m; materials of j's and k's gear; AGMA quality Q_v; finish; factors)."""

    name: str
    module: float | None
    face_width: float | None
    material: MaterialPart | None
    material_k: MaterialPart | None
    quality: int | None
    finish: str | None
    factors: GearFactorsPart | None
    module_at: KeyRef
    face_width_at: KeyRef


@dataclass(frozen=True)
class MomentBearingPart:
    """A moment bearing at the bearing centre: pitch diameter m, ratings C, C0 N."""

    type: str
    pitch_diameter: float
    C: float
    C0: float
    elements: int | None
    fw: float


@dataclass(frozen=True)
class RadialBearingPart:
    """One radial bearing at ``at`` m along the joint axis; ``angle`` rad (contact
    angle of an angular contact or tapered roller bearing)."""

    type: str
    at: float
    C: float
    C0: float
    angle: float | None
    f0: float | None
    locating: bool
    elements: int | None
    fw: float
    angle_at: KeyRef


@dataclass(frozen=True)
class BearingPart:
    """A joint's bearing block: its offset (m, also in ``Mechanism.bearing_offset``), one
    arrangement (``moment``, ``pair`` or ``single``; none: not sized) and its own life
    (h) and static safety targets (None: the file's defaults)."""

    joint: str
    offset: float
    moment: MomentBearingPart | None
    pair: tuple[RadialBearingPart, RadialBearingPart] | None
    single: RadialBearingPart | None
    life_hours: float | None
    static_safety: float | None


@dataclass(frozen=True)
class ActuatorPart:
    """An actuator's motor limits (N m, rad/s, W), rotor inertia (kg m²) and the largest
    allowed load/rotor inertia ratio; None where not given."""

    name: str
    peak_torque: float | None
    continuous_torque: float | None
    max_speed: float | None
    max_power: float | None
    rotor_inertia: float | None
    max_inertia_ratio: float | None


@dataclass(frozen=True)
class ReducerCataloguePart:
    """A reducer's catalogue data as given (SI: N m, rad/s, h); ``life_basis`` L10/L50."""

    rated_torque: float | None
    rated_input_speed: float | None
    rated_life: float | None
    life_basis: str | None
    repeated_peak_torque: float | None
    momentary_peak_torque: float | None
    max_input_speed_average: float | None
    max_input_speed_peak: float | None
    life_hours: float | None


@dataclass(frozen=True)
class ReducerPart:
    """A reducer's sizing keys: its ``kind`` (the life exponent) and ``catalogue``."""

    name: str
    kind: str | None
    catalogue: ReducerCataloguePart | None


@dataclass(frozen=True)
class SizingDefaults:
    """The file-level ``sizing:`` settings (the schema's defaults where not given);
    ``given``: the keys the file sets."""

    life_hours: float
    static_safety: float
    bending_safety: float
    contact_safety: float
    reliability: float
    bending_exponent: float
    contact_exponent: float
    quality: int
    finish: str
    mounting: str
    reversal_threshold: float
    given: frozenset[str]

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        """The settings' names, in the file's order."""
        return tuple(f.name for f in fields(cls) if f.name != "given")


@dataclass(frozen=True)
class SizingPart:
    """Every sizing key of the file (per gear pair, per joint with a bearing block, per
    actuator), the file-level defaults, and the file (for errors)."""

    file: str | None
    defaults: SizingDefaults
    gears: tuple[GearPart, ...]          # in the file's order
    bearings: tuple[BearingPart, ...]    # joints with a bearing block, file order
    actuators: tuple[ActuatorPart, ...]  # in the file's order
    reducers: tuple[ReducerPart, ...] = ()   # in the file's order

    def reducer(self, name: str) -> ReducerPart:
        return next(r for r in self.reducers if r.name == name)

    def gear(self, name: str) -> GearPart:
        return next(g for g in self.gears if g.name == name)

    def bearing(self, joint: str) -> BearingPart | None:
        return next((b for b in self.bearings if b.joint == joint), None)

    def actuator(self, name: str) -> ActuatorPart:
        return next(a for a in self.actuators if a.name == name)


# ---------------------------------------------------------------- builder
def _frozen(v):
    return tuple(_frozen(x) for x in v) if isinstance(v, list) else v


def copy_fields(cls, model, **given):
    """``cls`` (a frozen dataclass) from the schema ``model``'s same-named fields (lists
    as tuples), with ``given`` set explicitly (converted values, names, key refs)."""
    values = {f.name: _frozen(getattr(model, f.name)) for f in fields(cls)
              if f.name not in given}
    return cls(**values, **given)


def build_sizing_part(spec: MechanismSpec, lines: LineMap | None = None,
                      file: str | None = None) -> SizingPart:
    """The :class:`SizingPart` of a validated mechanism file (no checks: the sizing
    checks run when a report is built, naming the key and line kept here)."""
    from ..schema import LineMap, key_path
    from ..schema.sizing import SizingSpec
    lines = lines or LineMap()
    to_rad = math.pi / 180.0 if spec.angle_unit == "deg" else 1.0

    def at(*path) -> KeyRef:
        return KeyRef(key_path(path), lines.line_of(path))

    s = spec.sizing or SizingSpec()
    defaults = copy_fields(SizingDefaults, s, given=frozenset(
        s.model_fields_set if spec.sizing is not None else ()))

    def material(m):
        return None if m is None else copy_fields(MaterialPart, m)

    gears = tuple(
        copy_fields(GearPart, g, name=name, material=material(g.material),
                    material_k=material(g.material_k),
                    factors=(None if g.factors is None else copy_fields(
                        GearFactorsPart, g.factors, given=frozenset(g.factors.model_fields_set))),
                    module_at=at("gears", name, "module"),
                    face_width_at=at("gears", name, "face_width"))
        for name, g in (spec.gears or {}).items())

    def radial(rb, *path):
        return copy_fields(RadialBearingPart, rb,
                           angle=rb.angle * to_rad if rb.angle is not None else None,
                           angle_at=at(*path, "angle"))

    bearings = []
    for jname, joint in spec.joints.items():
        b = joint.bearing
        if b is None:
            continue
        base = ("joints", jname, "bearing")
        bearings.append(copy_fields(
            BearingPart, b, joint=jname,
            moment=None if b.moment is None else copy_fields(MomentBearingPart, b.moment),
            pair=(None if b.pair is None else
                  tuple(radial(rb, *base, "pair", i) for i, rb in enumerate(b.pair))),
            single=None if b.single is None else radial(b.single, *base, "single")))
    actuators = tuple(copy_fields(ActuatorPart, a, name=name)
                      for name, a in spec.actuators.items())
    reducers = tuple(
        ReducerPart(name=name, kind=r.kind,
                    catalogue=(None if r.catalogue is None
                               else copy_fields(ReducerCataloguePart, r.catalogue)))
        for name, r in (getattr(spec, "reducers", None) or {}).items())
    return SizingPart(file=file, defaults=defaults, gears=gears, bearings=tuple(bearings),
                      actuators=actuators, reducers=reducers)


def compiled_parts(spec: MechanismSpec, lines: LineMap | None = None,
                   file: str | None = None) -> dict:
    """The Mechanism's fields besides the dynamics (``compile_mechanism``'s hook): the
    file's angle unit (display), the :class:`SizingPart` and the content fingerprint
    (``summary.json``; ``report --results`` checks it), so nothing below reads the spec."""
    from .fingerprint import mechanism_fingerprint
    return {"angle_unit": spec.angle_unit, "sizing": build_sizing_part(spec, lines, file),
            "fingerprint": mechanism_fingerprint(spec)}
