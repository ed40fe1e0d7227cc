"""The columns of a trajectory file: valid names, the header (names, units in brackets,
the errors that name a column) and the column groups (angles, loads).

The rules are those of :mod:`grmtool.trajectory.csvio` (the file format); a Parquet file's
column names are checked by the same :func:`parse_header`.
"""
from __future__ import annotations

import csv
import difflib
import re
from collections.abc import Sequence

import numpy as np

from grmtool.errors import TrajectoryError

#: Optional load columns (end-effector frame): force in N, then moment in N m.
LOAD_COLUMNS = ("load_fx", "load_fy", "load_fz", "load_mx", "load_my", "load_mz")
ANGLE_UNITS = {"rad": 1.0, "deg": np.pi / 180.0}
_HEADER_UNIT = re.compile(r"^(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]*)\]$")
_UNIT_SPELLINGS = {
    "": {"deg": "deg", "°": "deg", "rad": "rad"},
    "_d": {"deg/s": "deg", "°/s": "deg", "rad/s": "rad"},
    "_dd": {f"{a}/{s}": u for a, u in (("deg", "deg"), ("°", "deg"), ("rad", "rad"))
            for s in ("s^2", "s²", "s2", "s**2")},
}


def valid_columns(coordinate_names: Sequence[str]) -> list[str]:
    """All valid column names for the given joint (or actuator) names, in file order."""
    names = ["t"]
    for c in coordinate_names:
        names += [c, f"{c}_d", f"{c}_dd"]
    return names + list(LOAD_COLUMNS)


def check_names(coords: Sequence[str], what: str, file: str) -> list[str]:
    valid = valid_columns(coords)
    seen: set[str] = set()
    for name in valid:
        if name in seen:
            raise TrajectoryError(
                f"the {what} names make two trajectory columns named '{name}' (a {what} "
                f"must not be named 't', 'load_..', or '<another {what}>_d'); rename it in "
                f"the mechanism file", file=file, key=name)
        seen.add(name)
    return valid


def looks_numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def unknown_hint(name: str, valid: list[str], space: str, joint_names: Sequence[str],
                  actuator_names: Sequence[str] | None) -> str:
    if space == "actuators" and name in joint_names:
        return (f" ('{name}' is a primary joint, but the file is read in actuator space, "
                f"where the columns are named after the actuators)")
    if space == "joints" and actuator_names is not None and name in actuator_names:
        return (f" ('{name}' is an actuator; a file of actuated joint angles must be read "
                f"in actuator space)")
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.6)
    if not close:
        close = [v for v in valid if v.lower() == name.lower()]
    return f" (did you mean '{close[0]}'?)" if close else ""


def strip_unit(name: str, coords: Sequence[str], file: str, lineno: int | None,
                units: dict[str, str] | None) -> str:
    """``waist[deg]`` -> ``waist``, recording the column's angle unit in ``units``; a unit
    a column cannot have is an error naming the column."""
    m = _HEADER_UNIT.match(name)
    if m is None:
        return name
    base, unit = m.group("name").strip(), " ".join(m.group("unit").split())
    compact = unit.replace(" ", "")
    for coord in coords:
        for suffix, spellings in _UNIT_SPELLINGS.items():
            if base == coord + suffix:
                if compact in spellings:
                    if units is not None:
                        units[base] = spellings[compact]
                    return base
                want = {"": "[deg] or [rad]", "_d": "[deg/s] or [rad/s]",
                        "_dd": "[deg/s^2] or [rad/s^2]"}[suffix]
                raise TrajectoryError(f"the unit [{unit}] of column '{name}' is not an angle"
                                      f" unit; this column takes {want}", file=file,
                                      key=name, line=lineno)
    fixed = {"t": ("s",), **{c: ("N",) for c in LOAD_COLUMNS[:3]},
             **{c: ("Nm", "N*m", "N·m") for c in LOAD_COLUMNS[3:]}}
    if base in fixed:
        if compact in fixed[base]:
            return base
        u = fixed[base][0].replace("Nm", "N m")
        raise TrajectoryError(f"the unit [{unit}] of column '{name}' is not one grmtool reads:"
                              f" '{base}' is in {u} (write '{base}[{u}]' or '{base}')",
                              file=file, key=name, line=lineno)
    return base


def parse_header(line: str, lineno: int, file: str, valid: list[str], required: list[str],
                  space: str, joint_names: Sequence[str],
                  actuator_names: Sequence[str] | None,
                  units: dict[str, str] | None = None) -> list[str]:
    try:
        cells = next(csv.reader([line]))
    except csv.Error as exc:
        raise TrajectoryError(f"cannot read the header: {exc}", file=file, line=lineno) from None
    names = [c.strip().lstrip("\ufeff").strip() for c in cells]
    coords = required[1:]
    names = [strip_unit(n, coords, file, lineno, units) if n.endswith("]") else n
             for n in names]
    if names and all(looks_numeric(n) for n in names if n) and any(names):
        if lineno is None:      # a Parquet file's column names
            raise TrajectoryError(f"the columns are named by numbers; name them "
                                  f"{', '.join(required)}, …", file=file)
        raise TrajectoryError(
            f"line {lineno} holds numbers, not a header; the first line must name the "
            f"columns, e.g. {','.join(required)}", file=file, line=lineno)
    if len(names) == 1 and (";" in names[0] or "\t" in names[0]):
        sep = "semicolons" if ";" in names[0] else "tabs"
        raise TrajectoryError(f"the header is separated by {sep}; columns must be separated "
                              f"by commas", file=file, key=names[0], line=lineno)
    seen: set[str] = set()
    for i, name in enumerate(names):
        if not name:
            raise TrajectoryError(f"column {i + 1} of the header has no name", file=file,
                                  line=lineno)
        if name in seen:
            raise TrajectoryError(f"duplicate column '{name}'", file=file, key=name,
                                  line=lineno)
        seen.add(name)
    valid_set = set(valid)
    for name in names:
        if name not in valid_set:
            hint = unknown_hint(name, valid, space, joint_names, actuator_names)
            raise TrajectoryError(f"unknown column '{name}'{hint}; valid columns are: "
                                  f"{', '.join(valid)}", file=file, key=name, line=lineno)
    for name in required:
        if name not in seen:
            what = ("time in s" if name == "t" else
                    "one column per primary joint, named after it" if space == "joints" else
                    "one column per actuator, named after it")
            raise TrajectoryError(f"required column '{name}' is missing ({what}: "
                                  f"{', '.join(required)})", file=file, key=name, line=lineno)
    return names


def apply_column_units(table: np.ndarray, names: list[str], units: dict[str, str],
                       angle_unit: str) -> None:
    """Convert the angle columns of ``table`` to rad (rad/s, rad/s²) in place: each by
    the unit its header declares, else by ``angle_unit``."""
    for i, name in enumerate(names):
        if name == "t" or name in LOAD_COLUMNS:
            continue
        factor = ANGLE_UNITS[units.get(name, angle_unit)]
        if factor != 1.0:          # (a column replaced: the table may be read-only columns)
            table[:, i] = table[:, i] * factor


def load_arrays(table: np.ndarray, col: dict[str, int]) -> list[np.ndarray | None]:
    """[force (M, 3) or None, moment (M, 3) or None] from the load columns present
    (missing components are 0; a group with no column at all is None)."""
    loads: list[np.ndarray | None] = []
    for group in (LOAD_COLUMNS[:3], LOAD_COLUMNS[3:]):
        if any(name in col for name in group):
            arr = np.zeros((table.shape[0], 3))
            for k, name in enumerate(group):
                if name in col:
                    arr[:, k] = table[:, col[name]]
            loads.append(arr)
        else:
            loads.append(None)
    return loads
