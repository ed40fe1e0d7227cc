"""Pydantic models of the optional sizing keys of a mechanism file (docs/sizing.md).

They feed ``grmtool report`` only: a mechanism file without them loads and analyses as
before. Same rules as the rest of the file: frozen, unknown keys are errors, numbers are
strict and finite. Lengths, forces and stresses are SI (m, N, Pa); angles (bearing contact
angles, a critical swing) are in the file's ``angle_unit``; speeds are rad/s whatever the
``angle_unit``.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

from .units import quantity

Positive = Annotated[float, Field(allow_inf_nan=False, gt=0)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


def Q(dim: str, **constraints):
    """A finite number key of dimension ``dim`` (see :mod:`.units`)."""
    return Annotated[(float, Field(allow_inf_nan=False, **constraints), *quantity(dim),
                      AfterValidator(float))]

MATERIAL_PRESETS = ("through-hardened", "carburized", "nitrided", "aluminium", "pom", "nylon")
MaterialPreset = Literal["through-hardened", "carburized", "nitrided", "aluminium", "pom",
                         "nylon"]
Finish = Literal["cast", "cut", "hobbed", "ground"]
Mounting = Literal["open", "commercial", "precision", "extra-precision"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class MaterialSpec(_Strict):
    """A gear material: a named ``preset`` (``through-hardened`` and ``nitrided`` need the
    Brinell ``hardness``; ``grade`` is the AGMA metallurgical grade of a steel), or explicit
    allowable stress numbers and elastic constants (Pa), which also override a preset's.
    ``contact_allowable`` may be left out for a material that is rated on bending only."""

    preset: MaterialPreset | None = None
    hardness: Annotated[float, Field(allow_inf_nan=False, ge=100, le=700)] | None = None
    grade: Literal[1, 2] = 1
    bending_allowable: Q("stress", gt=0) | None = None
    contact_allowable: Q("stress", gt=0) | None = None
    elastic_modulus: Q("stress", gt=0) | None = None
    poisson: Annotated[float, Field(allow_inf_nan=False, ge=0, lt=0.5)] | None = None

    @model_validator(mode="after")
    def _complete(self) -> "MaterialSpec":
        if self.preset is None:
            missing = [k for k in ("bending_allowable", "elastic_modulus", "poisson")
                       if getattr(self, k) is None]
            if missing:
                raise ValueError("give a preset (" + ", ".join(MATERIAL_PRESETS) + ") or the"
                                 " explicit values; missing: " + ", ".join(missing))
        elif self.preset in ("through-hardened", "nitrided") and self.hardness is None:
            if self.bending_allowable is None or self.contact_allowable is None:
                raise ValueError(f"preset '{self.preset}' needs the Brinell hardness"
                                 " (hardness: HB, e.g. 300)")
        return self


class GearFactorsSpec(_Strict):
    """Overrides of the AGMA 2001 factors (each defaults as docs/sizing.md says):
    ``overload`` K_o, ``load_distribution`` K_H (else from ``mounting``, ``crowned`` and
    ``centred``), ``rim_thickness`` K_B, ``geometry`` [J of j's gear, J of k's gear],
    ``reliability`` R for K_R, ``temperature`` K_T, ``surface`` Z_R."""

    overload: Positive = 1.0
    load_distribution: Annotated[float, Field(allow_inf_nan=False, ge=1)] | None = None
    mounting: Mounting | None = None
    crowned: bool = False
    centred: bool = False
    rim_thickness: Positive = 1.0
    geometry: Annotated[list[Positive], Field(min_length=2, max_length=2)] | None = None
    reliability: Annotated[float, Field(allow_inf_nan=False, ge=0.5, le=0.9999)] | None = None
    temperature: Positive = 1.0
    surface: Positive = 1.0


#: The catalogues' load factor f_w (THK, IKO, slewing rings: 1-1.2 smooth, 1.2-1.5 normal,
#: 1.5-3 with shocks): the equivalent dynamic load P is multiplied by it for the life.
LoadFactor = Annotated[float, Field(allow_inf_nan=False, ge=1, le=10)]


class MomentBearingSpec(_Strict):
    """One moment-carrying bearing at the bearing centre: crossed roller or four-point
    contact ball bearing, its pitch diameter (m), dynamic and static load ratings C, C0 (N),
    optionally its number of rolling elements (for the critical swing) and the load factor
    ``fw`` (≥ 1) that multiplies the equivalent dynamic load P for the life."""

    type: Literal["crossed-roller", "four-point-contact"]
    pitch_diameter: Q("length", gt=0)
    C: Q("force", gt=0)
    C0: Q("force", gt=0)
    elements: Annotated[int, Field(ge=3)] | None = None
    fw: LoadFactor = 1.0


class RadialBearingSpec(_Strict):
    """One bearing of a pair, at ``at`` (m) along the joint axis from the bearing centre.
    ``angle``: contact angle (angular contact, 20-45 degrees; tapered roller). ``f0``:
    the deep-groove calculation factor of the catalogue (default 14). ``locating``: this
    bearing takes the axial load (exactly one of the pair). ``fw``: the load factor (≥ 1)
    that multiplies the equivalent dynamic load P for the life. As the ``single`` bearing of
    a joint it sits at the bearing centre (``at`` 0, left out) and takes the axial load."""

    type: Literal["deep-groove", "angular-contact", "tapered-roller", "cylindrical-roller"]
    at: Q("length") = 0.0
    C: Q("force", gt=0)
    C0: Q("force", gt=0)
    angle: Q("angle", gt=0) | None = None
    f0: Positive | None = None
    locating: bool = False
    elements: Annotated[int, Field(ge=3)] | None = None
    fw: LoadFactor = 1.0

    @model_validator(mode="after")
    def _angle(self) -> "RadialBearingSpec":
        if self.type in ("angular-contact", "tapered-roller") and self.angle is None:
            raise ValueError(f"a {self.type} bearing needs its contact angle (angle: …)")
        if self.type in ("deep-groove", "cylindrical-roller") and self.angle is not None:
            raise ValueError(f"a {self.type} bearing has no contact angle; remove 'angle'")
        if self.f0 is not None and self.type != "deep-groove":
            raise ValueError("f0 is the calculation factor of a deep-groove ball bearing only")
        if self.type == "cylindrical-roller" and self.locating:
            raise ValueError("a cylindrical roller bearing takes no axial load here; make the"
                             " other bearing of the pair the locating one")
        return self


class SizingSpec(_Strict):
    """Defaults of ``grmtool report`` for every part (each part may override some):
    the life the duty cycle is repeated for (h), required safety factors (static for
    bearings, bending and contact for gears), the AGMA reliability, the S-N exponents of
    the gear load equivalence, the default gear quality number Q_v, tooth finish and
    mounting, and the flank-load ratio above which bending counts as reversed."""

    life_hours: Q("time", gt=0) = 20000.0
    static_safety: Positive = 2.0
    bending_safety: Positive = 1.5
    contact_safety: Positive = 1.2
    reliability: Annotated[float, Field(allow_inf_nan=False, ge=0.5, le=0.9999)] = 0.99
    bending_exponent: Positive = 8.7
    contact_exponent: Positive = 6.6
    quality: Annotated[int, Field(ge=6, le=11)] = 8
    finish: Finish = "cut"
    mounting: Mounting = "commercial"
    reversal_threshold: Annotated[float, Field(allow_inf_nan=False, gt=0, le=1)] = 0.1


class ReducerCatalogueSpec(_Strict):
    """A reducer's catalogue data for ``grmtool report`` (docs/sizing.md, "Reducers"):
    ``rated_torque`` (output, N m) at ``rated_input_speed`` (rad/s) for ``rated_life``
    (h), which is an ``L10`` or ``L50`` life (``life_basis``; strain-wave makers state
    L50, cycloidal makers L10); ``repeated_peak_torque`` (the start/stop limit),
    ``momentary_peak_torque`` (the emergency limit), ``max_input_speed_average`` and
    ``max_input_speed_peak`` (rad/s). Every key is optional; a check whose data is
    missing is reported incomplete."""

    rated_torque: Q("torque", gt=0) | None = None
    rated_input_speed: Q("speed", gt=0) | None = None
    rated_life: Q("time", gt=0) | None = None
    life_basis: Literal["L10", "L50"] | None = None
    repeated_peak_torque: Q("torque", gt=0) | None = None
    momentary_peak_torque: Q("torque", gt=0) | None = None
    max_input_speed_average: Q("speed", gt=0) | None = None
    max_input_speed_peak: Q("speed", gt=0) | None = None
    life_hours: Q("time", gt=0) | None = None

    @model_validator(mode="after")
    def _limits(self) -> "ReducerCatalogueSpec":
        if (self.repeated_peak_torque is not None and self.momentary_peak_torque is not None
                and self.momentary_peak_torque < self.repeated_peak_torque):
            raise ValueError("momentary_peak_torque must be at least repeated_peak_torque"
                             " (the emergency limit is the higher one)")
        if (self.max_input_speed_average is not None and self.max_input_speed_peak is not None
                and self.max_input_speed_peak < self.max_input_speed_average):
            raise ValueError("max_input_speed_peak must be at least max_input_speed_average")
        return self
