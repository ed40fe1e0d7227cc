"""Numbers with units in a mechanism file: ``"2 mm"``, ``"3000 rpm"``, ``"1.2 kg cm^2"``.

Every number key of the format has a dimension (:data:`DIMENSIONS`), declared on its type
with :func:`quantity`. A bare number is in the key's canonical unit (SI; angles in the
file's ``angle_unit``; ``life_hours`` in hours) unless the optional top-level ``units:``
block says otherwise for its dimension (``units: {length: mm, speed: rpm}``). A string is
read as a number with its unit by pint, checked against the key's dimension and converted
to the canonical unit, so the validated spec holds canonical numbers only.

pint is imported only when a file holds a unit string or a ``units:`` block: a file
without them never imports it (its registry takes about half a second to build).
"""
from __future__ import annotations

import math
import re
from contextvars import ContextVar
from dataclasses import dataclass, field

from pydantic import BeforeValidator

# dimension -> (canonical unit as pint reads it, how the docs write it, examples)
DIMENSIONS: dict[str, tuple[str, str, str]] = {
    "length": ("m", "m", "mm, cm, in"),
    "angle": ("", "the file's angle_unit", "deg, rad"),
    "mass": ("kg", "kg", "g, lb"),
    "inertia": ("kg * m ** 2", "kg m^2", "kg cm^2, g mm^2"),
    "force": ("N", "N", "kN, lbf"),
    "torque": ("N * m", "N m", "mN m, N cm"),
    "stress": ("Pa", "Pa", "MPa, GPa, psi"),
    "speed": ("rad / s", "rad/s", "rpm, deg/s, rev/s"),
    "power": ("W", "W", "kW, hp"),
    "acceleration": ("m / s ** 2", "m/s^2", "mm/s^2"),
    "time": ("h", "h", "s, min, day, year"),
    "damping": ("N * m * s", "N m s/rad", "mN m s, N mm s"),
}
# dimensions whose bare numbers the ``units:`` block may set (angle: via angle_unit)
BLOCK_DIMENSIONS = ("length", "angle", "mass", "inertia", "force", "torque", "stress",
                    "speed", "power", "acceleration")
_NUMBER = re.compile(r"^\s*[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)(?:[eE][-+]?[0-9]+)?\s*$")


@dataclass
class UnitContext:
    """What bare numbers mean while one file is validated."""

    angle_unit: str = "deg"
    declared_angle_unit: str | None = None     # the file's own angle_unit key, if given
    factors: dict[str, float] = field(default_factory=dict)   # dimension -> to canonical


CURRENT: ContextVar[UnitContext] = ContextVar("grmtool_units", default=UnitContext())

_REGISTRY = None


# pint probes these optional packages on import; dask alone (installed with the sweep
# extra) takes seconds to import, and grmtool uses none of them with pint
_PINT_OPTIONAL = ("dask", "xarray", "babel", "uncertainties")


def registry():
    """The pint unit registry (built once, on first use; its parsed definitions are
    cached beside the generated kernels, which takes building it from 1 s to 0.3 s)."""
    global _REGISTRY
    if _REGISTRY is None:
        import sys
        blocked = [m for m in _PINT_OPTIONAL if m not in sys.modules]
        for m in blocked:
            sys.modules[m] = None          # makes `import m` fail fast inside pint
        try:
            import pint
        finally:
            for m in blocked:
                if sys.modules.get(m, 0) is None:
                    del sys.modules[m]
        try:
            from ..dynamics.generated import cache_dir
            _REGISTRY = pint.UnitRegistry(cache_folder=cache_dir() / "pint")
        except Exception:                  # an unwritable or damaged cache: parse anew
            _REGISTRY = pint.UnitRegistry()
        for alias in ("rev = revolution", "RPM = revolutions_per_minute"):
            try:                          # how catalogues write them
                _REGISTRY.define(alias)
            except Exception:
                pass
    return _REGISTRY


def _target(dim: str, angle_unit: str) -> str:
    if dim == "angle":
        return "degree" if angle_unit == "deg" else "radian"
    return DIMENSIONS[dim][0]


def _describe(ureg, units) -> str:
    """'a mass', 'a length', … or pint's dimensionality of ``units``."""
    dims = ureg.get_dimensionality(units)
    rad = dict(ureg.get_root_units(units)[1]._units).get("radian", 0)
    for name in ("length", "mass", "force", "torque", "stress", "power", "acceleration",
                 "inertia", "time"):
        ref = _target(name, "rad")
        if ureg.get_dimensionality(ref) == dims and rad == 0:
            return f"a {name}" if name not in ("inertia", "acceleration") else f"an {name}"
    if rad == 1 and not dims:
        return "an angle"
    if rad == 1 and ureg.get_dimensionality("1/s") == dims:
        return "a speed"
    return "dimensionless" if not dims else f"of dimension {dims}"


def _needs(dim: str) -> str:
    article = "an" if dim[0] in "aeiou" else "a"
    if dim == "angle":
        return "an angle (deg or rad)"
    return f"{article} {dim} ({DIMENSIONS[dim][1]}, or e.g. {DIMENSIONS[dim][2]})"


def convert(text: str, dim: str, angle_unit: str = "deg", key: str = "the key") -> float:
    """The number of ``text`` (a number with a unit) in the canonical unit of ``dim``.
    Raises ValueError (a one-line message) when it is not one, or of another dimension."""
    if _NUMBER.match(text):
        raise ValueError(f"'{text}' is text: write the number unquoted, or with its unit;"
                         f" {key} needs {_needs(dim)}")
    if not re.match(r"\s*[-+]?\.?[0-9]", text):
        example = DIMENSIONS[dim][2].split(",")[0]
        raise ValueError(f"Input should be a valid number, got str '{text}' ({key} needs"
                         f" {_needs(dim)}; a number with its unit is written e.g. '2 {example}')")
    ureg = registry()
    try:
        q = ureg.Quantity(text.strip())
    except Exception:
        raise ValueError(f"cannot read '{text}' as a number with a unit (e.g. '2 mm',"
                         f" '3000 rpm'); {key} needs {_needs(dim)}") from None
    if not isinstance(q, ureg.Quantity) or q.unitless:
        raise ValueError(f"'{text}' has no unit; {key} needs {_needs(dim)}")
    target = ureg.Unit(_target(dim, angle_unit))
    rad_have = dict(ureg.get_root_units(q.units)[1]._units).get("radian", 0)
    rad_want = dict(ureg.get_root_units(target)[1]._units).get("radian", 0)
    if (ureg.get_dimensionality(q.units) != ureg.get_dimensionality(target)
            or rad_have != rad_want):
        what = _describe(ureg, q.units)
        hint = ""
        if dim == "speed" and what == "of dimension 1 / [time]":
            hint = " ('Hz' and '1/min' name no angle: write rpm, rev/s or rad/s)"
        raise ValueError(f"'{text}' is {what}, but {key} needs {_needs(dim)}{hint}")
    try:
        value = float(q.to(target).magnitude)
    except Exception:
        raise ValueError(f"cannot convert '{text}' to {DIMENSIONS[dim][1]}") from None
    if not math.isfinite(value):
        raise ValueError(f"'{text}' is not a finite number")
    return value


def block_factor(text: str, dim: str) -> float:
    """What one bare number means in the canonical unit, for ``units: {dim: text}``."""
    example = DIMENSIONS[dim][2].split(",")[0]
    if not isinstance(text, str) or not text.strip() or _NUMBER.match(text):
        raise ValueError(f"give the unit of bare {dim} numbers, e.g. {dim}: {example}")
    try:
        return convert("1 " + text.strip(), dim)
    except ValueError:
        pass
    ureg = registry()
    try:
        what = _describe(ureg, ureg.Unit(text.strip()))
    except Exception:
        raise ValueError(f"'{text}' is not a unit grmtool knows; {dim} needs {_needs(dim)}") from None
    raise ValueError(f"'{text}' is {what}, not {_needs(dim)}")


def _converter(dim: str):
    def before(value, info):
        ctx = CURRENT.get()
        if isinstance(value, str):
            return convert(value, dim, ctx.angle_unit, info.field_name or "the key")
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            factor = ctx.factors.get(dim)
            if factor is not None and factor != 1.0:
                return float(value) * factor
        return value
    return before


class Dimension:
    """Annotation marker: the dimension of a number key (for the JSON Schema and docs)."""

    def __init__(self, dim: str):
        self.dim = dim

    def __get_pydantic_json_schema__(self, core_schema, handler):
        js = handler(core_schema)
        canonical = DIMENSIONS[self.dim][1]
        return {"anyOf": [js, {"type": "string",
                               "description": f"a number with a unit, e.g. '1 {DIMENSIONS[self.dim][2].split(',')[0]}'"}],
                "x-dimension": self.dim, "x-unit": canonical,
                "description": f"{self.dim}; a bare number is in {canonical}"
                               + (" (default deg)" if self.dim == "angle" else
                                  " unless `units:` says otherwise" if self.dim in BLOCK_DIMENSIONS
                                  else "")}


def quantity(dim: str) -> tuple:
    """Metadata for ``Annotated[float, *quantity("length"), Field(...)]``."""
    if dim not in DIMENSIONS:
        raise KeyError(dim)
    return (BeforeValidator(_converter(dim)), Dimension(dim))


def dimension_of(annotation) -> str | None:
    """The dimension declared on a (possibly Optional / list of) annotated number type."""
    import typing
    for meta in getattr(annotation, "__metadata__", ()):
        if isinstance(meta, Dimension):
            return meta.dim
    for arg in typing.get_args(annotation):
        dim = dimension_of(arg)
        if dim is not None:
            return dim
    return None


def context_of(data) -> UnitContext:
    """The unit context of a mechanism file's raw data; entries of a ``units:`` block that
    are not valid are left out here (the schema reports them at their key)."""
    ctx = UnitContext()
    if not isinstance(data, dict):
        return ctx
    declared = data.get("angle_unit")
    if declared in ("deg", "rad"):
        ctx.declared_angle_unit = declared
        ctx.angle_unit = declared
    units = data.get("units")
    if isinstance(units, dict):
        if units.get("angle") in ("deg", "rad") and declared is None:
            ctx.angle_unit = units["angle"]
        for dim in BLOCK_DIMENSIONS:
            if dim == "angle" or dim not in units:
                continue
            try:
                ctx.factors[dim] = block_factor(units[dim], dim)
            except ValueError:
                pass
    return ctx
