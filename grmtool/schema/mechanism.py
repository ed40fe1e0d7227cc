"""Pydantic models of the mechanism file (spec section 3).

Every model is frozen and forbids unknown keys, so a typo is an error, not a silent
default. Numbers are strict (``.nan`` is rejected, so is a name where a number belongs);
a number may carry its unit as a string (``"20 deg"``, ``"2 mm"``), converted on
validation by :mod:`.units`, which also applies the ``units:`` block. The validated spec
holds SI numbers, and angles in the file's ``angle_unit``; those are converted to
radians once, in :mod:`grmtool.model.compile`.
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field,
                      model_validator)

from .units import BLOCK_DIMENSIONS, CURRENT, block_factor, context_of, quantity
from .sizing import (Finish, GearFactorsSpec, MaterialSpec, MomentBearingSpec,
                     RadialBearingSpec, ReducerCatalogueSpec, SizingSpec)

# AfterValidator(float): a number read as yamlio.TextFloat is held as a plain float
Finite = Annotated[float, Field(allow_inf_nan=False), AfterValidator(float)]
NonNegative = Annotated[float, Field(allow_inf_nan=False, ge=0), AfterValidator(float)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]


def Q(dim: str, **constraints):
    """A finite number key of dimension ``dim`` (see :mod:`.units`): a bare number in the
    canonical unit, or a string with its unit."""
    return Annotated[(float, Field(allow_inf_nan=False, **constraints), *quantity(dim),
                      AfterValidator(float))]


def QVec3(dim: str):
    return Annotated[list[Q(dim)], Field(min_length=3, max_length=3)]


def _name_text(value):
    """A name written like a number with an exponent (``1e3``) is the text as written."""
    from .yamlio import TextFloat
    return value.text if isinstance(value, TextFloat) else value


Name = Annotated[str, BeforeValidator(_name_text), Field(min_length=1)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class InertiaSpec(_Strict):
    """Inertia tensor about the centre of mass, in the link frame (kg m^2).

    Either the six components ``{xx, yy, zz, xy, xz, yz}`` (the products default to 0),
    or, for a secondary (axisymmetric) link, ``{axial: J, transverse: I}`` meaning
    diag(I, I, J).
    """

    xx: Q("inertia") | None = None
    yy: Q("inertia") | None = None
    zz: Q("inertia") | None = None
    xy: Q("inertia") = 0.0
    xz: Q("inertia") = 0.0
    yz: Q("inertia") = 0.0
    axial: Q("inertia") | None = None
    transverse: Q("inertia") | None = None

    @model_validator(mode="after")
    def _one_form(self) -> "InertiaSpec":
        full = [self.xx, self.yy, self.zz]
        sym = [self.axial, self.transverse]
        # a product of inertia counts as given when it is not zero, so that a model
        # written back out (with xy = xz = yz = 0 spelled out) loads again
        products = any(v != 0.0 for v in (self.xy, self.xz, self.yz))
        if any(v is not None for v in sym):
            if any(v is not None for v in full) or products:
                raise ValueError("give either {axial, transverse} or {xx, yy, zz, xy, xz, yz},"
                                 " not both")
            if any(v is None for v in sym):
                raise ValueError("{axial, transverse} needs both values")
        elif any(v is not None for v in full) or products:
            if any(v is None for v in full):
                raise ValueError("a full tensor needs xx, yy and zz (xy, xz, yz default to 0)")
        return self

    def matrix(self) -> list[list[float]]:
        """The 3x3 tensor as nested lists."""
        if self.axial is not None:
            i, j = self.transverse, self.axial
            return [[i, 0.0, 0.0], [0.0, i, 0.0], [0.0, 0.0, j]]
        xx, yy, zz = (v or 0.0 for v in (self.xx, self.yy, self.zz))
        return [[xx, self.xy, self.xz], [self.xy, yy, self.yz], [self.xz, self.yz, zz]]


class LinkSpec(_Strict):
    """A rigid link: mass (kg), centre of mass (m) and inertia in the link frame."""

    mass: Q("mass", ge=0) = 0.0
    com: QVec3("length") = [0.0, 0.0, 0.0]
    inertia: InertiaSpec = InertiaSpec()


class DHSpec(_Strict):
    """Distal Denavit-Hartenberg parameters of the child frame from the parent frame.

    ``a`` and ``d`` in m; ``alpha`` and ``theta`` in the file's angle unit. For a primary
    joint ``theta`` is the constant offset added to the joint variable; for a secondary
    joint it is constant.
    """

    a: Q("length") = 0.0
    alpha: Q("angle") = 0.0
    d: Q("length") = 0.0
    theta: Q("angle") = 0.0


class BearingFrictionSpec(_Strict):
    """Friction of a joint's bearings (docs/theory.md section 10): the simplified catalogue
    model M = mu P d/2 + drag, P = F_r + F_a + 2 M_tilt/d from the joint's reactions,
    opposing the joint's relative rotation. ``mu``: the bearing's friction coefficient
    (e.g. 0.0015 deep-groove ball, 0.0025 crossed roller); ``diameter``: its bore or mean
    diameter d (m); ``drag``: a constant torque (seals, N m)."""

    mu: Annotated[float, Field(allow_inf_nan=False, ge=0, le=1), AfterValidator(float)]
    diameter: Q("length", gt=0)
    drag: Q("torque", ge=0) = 0.0


class BearingSpec(_Strict):
    """Where the joint's bearing centre is: ``offset`` (m) along the joint axis from the
    joint frame's default origin. For ``grmtool report`` (optional): the arrangement, one
    ``moment`` bearing, a ``pair`` of radial bearings or a ``single`` radial bearing (it
    carries no tilting moment), the target ``life_hours`` and the required
    ``static_safety`` s0 (defaults from ``sizing``)."""

    offset: Q("length") = 0.0
    moment: MomentBearingSpec | None = None
    pair: Annotated[list[RadialBearingSpec], Field(min_length=2, max_length=2)] | None = None
    single: RadialBearingSpec | None = None
    life_hours: Q("time", gt=0) | None = None
    static_safety: Annotated[float, Field(allow_inf_nan=False, gt=0)] | None = None
    friction: BearingFrictionSpec | None = None

    @model_validator(mode="after")
    def _arrangement(self) -> "BearingSpec":
        if sum(x is not None for x in (self.moment, self.pair, self.single)) > 1:
            raise ValueError("give one arrangement: a moment bearing, a pair or a single"
                             " bearing, not two")
        if self.single is not None and self.single.at != 0.0:
            raise ValueError("a single bearing sits at the bearing centre: place it with"
                             " bearing.offset, not 'at'")
        if self.pair is not None:
            unplaced = [i for i, b in enumerate(self.pair) if "at" not in b.model_fields_set]
            if unplaced:
                raise ValueError("each bearing of a pair needs its axial position 'at' (m from"
                                 f" the bearing centre); pair[{unplaced[0]}] has none")
            if sum(b.locating for b in self.pair) != 1:
                raise ValueError("exactly one bearing of a pair is the locating one"
                                 " (locating: true); it takes the axial load")
            if self.pair[0].at == self.pair[1].at:
                raise ValueError("the two bearings of a pair must sit at different axial"
                                 " positions ('at') to carry a moment")
        return self


class OriginSpec(_Strict):
    """URDF-style placement of a joint: the child frame is the parent frame moved by
    ``xyz`` (m, in the parent frame) and turned by ``rpy`` (fixed-axis roll, pitch, yaw:
    R = Rz(yaw) Ry(pitch) Rx(roll), in the file's angle unit)."""

    xyz: QVec3("length") = [0.0, 0.0, 0.0]
    rpy: QVec3("angle") = [0.0, 0.0, 0.0]


class JointSpec(_Strict):
    """A revolute joint from ``parent`` to ``child``, placed either by ``dh`` (distal
    Denavit-Hartenberg) or, with URDF's meaning, by ``origin`` and ``axis`` (the child
    frame is the parent frame moved by the origin; the joint turns about ``axis``, a
    direction in the child frame through its origin)."""

    parent: Name
    child: Name
    dh: DHSpec | None = None
    origin: OriginSpec | None = None
    axis: Vec3 | None = None
    bearing: BearingSpec | None = None

    @model_validator(mode="after")
    def _one_placement(self) -> "JointSpec":
        if self.dh is not None and (self.origin is not None or self.axis is not None):
            raise ValueError("place the joint either by dh or by origin and axis, not both")
        if self.origin is not None and self.axis is None:
            raise ValueError("a joint placed by origin needs its axis: [x, y, z] (a direction"
                             " in the child frame; URDF's default [1, 0, 0] is not assumed)")
        if self.axis is not None and sum(v * v for v in self.axis) < 1e-24:
            raise ValueError("axis must be a non-zero direction")
        if self.dh is None and self.axis is None:
            object.__setattr__(self, "dh", DHSpec())
        return self

    @property
    def urdf_form(self) -> bool:
        """True when the joint is placed by origin and axis."""
        return self.axis is not None


class MeshFrictionSpec(_Strict):
    """The mean flank friction coefficient ``mu`` of a gear pair; its efficiency is
    1 - mu H_V with the tooth loss factor H_V of ISO/TR 14179-2 (from the teeth, the
    pressure angle and the contact ratio of standard full-depth teeth; docs/theory.md
    section 10)."""

    mu: Annotated[float, Field(allow_inf_nan=False, ge=0, le=1), AfterValidator(float)]


class GearSpec(_Strict):
    """A gear pair ``[actuator side j, output side k]`` whose contact point is fixed in
    ``carrier`` and given there (m). For ``grmtool report`` (optional): ``module`` (m; the
    outer module of a bevel pair; else derived from the pitch radius and the teeth),
    ``face_width`` (m), ``material`` (both gears, or j's when ``material_k`` is given),
    AGMA quality number ``quality`` Q_v, tooth ``finish`` (Barth factor) and ``factors``."""

    links: Annotated[list[Name], Field(min_length=2, max_length=2)]
    teeth: Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=2, max_length=2)]
    carrier: Name
    contact: QVec3("length")
    pressure_angle: Q("angle", gt=0) | None = None
    module: Q("length", gt=0) | None = None
    face_width: Q("length", gt=0) | None = None
    material: MaterialSpec | None = None
    material_k: MaterialSpec | None = None
    quality: Annotated[int, Field(ge=6, le=11)] | None = None
    finish: Finish | None = None
    factors: GearFactorsSpec | None = None
    friction: MeshFrictionSpec | None = None
    efficiency: Annotated[float, Field(allow_inf_nan=False, gt=0, le=1),
                          AfterValidator(float)] | None = None

    @model_validator(mode="after")
    def _one_loss_form(self) -> "GearSpec":
        if self.friction is not None and self.efficiency is not None:
            raise ValueError("give the mesh loss once: either friction: {mu: ...} or"
                             " efficiency: ..., not both")
        return self


class RotorFrictionSpec(_Strict):
    """Friction of a motor's rotor and its bearings: ``viscous`` b (N m s/rad) and
    ``coulomb`` tau_c (N m); the motor supplies b omega + tau_c tanh(omega/omega_s) on top
    of the load (omega the rotor's speed, omega_s ``friction_speed_scale``)."""

    viscous: Q("damping", ge=0) = 0.0
    coulomb: Q("torque", ge=0) = 0.0


def _reducer_ratio(value) -> float:
    value = float(value)
    if abs(value) <= 1.0:
        raise ValueError(f"ratio {value:g}: a reducer's ratio N has |N| > 1 (input turns N"
                         " times the output, relative to the housing; the sign says whether"
                         " they turn the same way)")
    if abs(value) > 1e6:
        raise ValueError(f"ratio {value:g} is too large: |N| is at most 1e6")
    return value


class ReducerSpec(_Strict):
    """A compact reducer (strain-wave or cycloidal gearbox) between ``input`` (the wave
    generator or input shaft, carrying the motor's rotor) and ``output``, both turning
    relative to ``housing`` about one common axis; ``ratio`` N is signed and says
    (rotation of input rel. housing) = N (rotation of output rel. housing), each about its
    own joint's axis (docs/formats.md, "Reducers"). ``kind`` (``strain_wave`` or
    ``cycloidal``) sets the life exponent of ``grmtool report``; ``catalogue`` holds the
    maker's ratings; ``efficiency`` (optional, 0 < eta <= 1) the reducer's loss: the
    input torque is the output torque / (N eta) when the input drives, times eta / N when
    back-driven."""

    input: Name
    output: Name
    housing: Name
    ratio: Annotated[float, Field(allow_inf_nan=False), AfterValidator(_reducer_ratio)]
    kind: Literal["strain_wave", "cycloidal"] | None = None
    catalogue: ReducerCatalogueSpec | None = None
    efficiency: Annotated[float, Field(allow_inf_nan=False, gt=0, le=1),
                          AfterValidator(float)] | None = None
    # ^ catalogue efficiency eta (0 < eta <= 1): input torque = output torque / (N eta) when
    #   the input drives, times eta / N when back-driven (docs/theory.md section 10)


class ActuatorSpec(_Strict):
    """A motor acting on ``joint`` (stator on the parent, rotor on the child). Optional
    limits for ``grmtool report``: ``peak_torque`` and ``continuous_torque`` (N m, the
    latter against the RMS torque), ``max_speed`` (rad/s) and ``max_power`` (W);
    ``rotor_inertia`` (kg m², the rotor's inertia about its axis, part of the joint's child
    link; default: that link's axial inertia when it is a secondary link) and
    ``max_inertia_ratio`` (the largest reflected-load-to-rotor inertia ratio allowed)."""

    joint: Name
    peak_torque: Q("torque", gt=0) | None = None
    continuous_torque: Q("torque", gt=0) | None = None
    max_speed: Q("speed", gt=0) | None = None
    max_power: Q("power", gt=0) | None = None
    rotor_inertia: Q("inertia", gt=0) | None = None
    max_inertia_ratio: Annotated[float, Field(allow_inf_nan=False, gt=0)] | None = None
    friction: RotorFrictionSpec | None = None


class PayloadSpec(_Strict):
    """A rigid body fixed to the end effector, in the end effector's frame."""

    mass: Q("mass", ge=0) = 0.0
    com: QVec3("length") = [0.0, 0.0, 0.0]
    inertia: InertiaSpec = InertiaSpec()


class LoadSpec(_Strict):
    """A constant force at ``point`` plus a free couple, applied to the end effector by
    the environment, in the end effector's frame (N, N m, m)."""

    force: QVec3("force") = [0.0, 0.0, 0.0]
    moment: QVec3("torque") = [0.0, 0.0, 0.0]
    point: QVec3("length") = [0.0, 0.0, 0.0]


def _block_unit(dim: str):
    def check(text: str | None) -> str | None:
        if text is not None:
            block_factor(text, dim)
        return text
    return AfterValidator(check)


def _block_angle(unit: str | None) -> str | None:
    declared = CURRENT.get().declared_angle_unit
    if unit is not None and declared is not None and declared != unit:
        raise ValueError(f"'{unit}' disagrees with angle_unit: {declared}; give the angle"
                         " unit once")
    return unit


class UnitsSpec(_Strict):
    """What a bare number means, per dimension (each key sets its own dimension only:
    ``length: mm`` leaves inertias in kg m^2 and gravity in m/s^2). ``angle`` is another
    spelling of ``angle_unit``. Any number may also carry its own unit as a string
    (``"2 mm"``, ``"3000 rpm"``), whatever this block says."""

    length: Annotated[str, _block_unit("length")] | None = None
    angle: Annotated[Literal["deg", "rad"], AfterValidator(_block_angle)] | None = None
    mass: Annotated[str, _block_unit("mass")] | None = None
    inertia: Annotated[str, _block_unit("inertia")] | None = None
    force: Annotated[str, _block_unit("force")] | None = None
    torque: Annotated[str, _block_unit("torque")] | None = None
    stress: Annotated[str, _block_unit("stress")] | None = None
    speed: Annotated[str, _block_unit("speed")] | None = None
    power: Annotated[str, _block_unit("power")] | None = None
    acceleration: Annotated[str, _block_unit("acceleration")] | None = None


class MechanismSpec(_Strict):
    """A geared robotic mechanism file (spec section 3)."""

    name: Name
    description: str = ""
    angle_unit: Literal["deg", "rad"] = "deg"
    units: UnitsSpec | None = None
    gravity: QVec3("acceleration") = [0.0, 0.0, -9.81]
    base: Name
    end_effector: Name
    links: dict[Name, LinkSpec]
    joints: dict[Name, JointSpec]
    gears: dict[Name, GearSpec] | None = None
    reducers: dict[Name, ReducerSpec] | None = None
    actuators: dict[Name, ActuatorSpec]
    payload: PayloadSpec | None = None
    load: LoadSpec | None = None
    sizing: SizingSpec | None = None
    friction_speed_scale: Q("speed", gt=0) = 0.01
    # ^ omega_s of the friction regularisation tanh(omega/omega_s) (docs/theory.md s. 10)

    @model_validator(mode="wrap")
    @classmethod
    def _in_units(cls, data, handler):
        """Validate with the file's units in force (bare numbers, unit strings)."""
        ctx = context_of(data)
        if (isinstance(data, dict) and "angle_unit" not in data
                and isinstance(data.get("units"), dict)
                and data["units"].get("angle") in ("deg", "rad")):
            data = {**data, "angle_unit": data["units"]["angle"]}
        token = CURRENT.set(ctx)
        try:
            return handler(data)
        finally:
            CURRENT.reset(token)
