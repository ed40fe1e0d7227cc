"""Reading and writing trajectory CSV files (model.md section 8).

File format
-----------
A header row, then one row per sample, comma separated:

- ``t`` (s, strictly increasing), required;
- one column per primary joint named after the joint (rad), required: the joint
  variable, so the D–H angle is the mechanism file's ``theta`` offset plus this value;
- ``<joint>_d`` (rad/s) and ``<joint>_dd`` (rad/s²), optional, per joint and per rate;
- ``load_fx, load_fy, load_fz`` (N) and ``load_mx, load_my, load_mz`` (N m), optional,
  in the end-effector frame.

Columns may come in any order. Line numbers in errors are 1-based lines of the file
(the header is line 1); ``key`` is the column name.

Decisions
---------
- **Strict header.** Names are compared exactly (case-sensitive) after stripping
  surrounding whitespace. A column that is not one of the valid names is an error that
  lists the valid names (a typo such as ``waist_dd`` written ``wasit_dd`` must not be
  ignored), with a "did you mean" hint. Duplicate and unnamed columns are errors. A
  first line that is all numbers is reported as a missing header. A one-column header
  containing ``;`` or a tab is reported as a wrong separator.
- **Tolerated:** a UTF-8 byte-order mark (and UTF-16 with a BOM, as some spreadsheets
  save "Unicode text"), Windows (CRLF) and old Mac (CR) line endings, blank lines before
  the header, blank trailing lines (also trailing lines of only commas, which
  spreadsheets write for formatted empty rows), spaces around numbers, and quoted cells.
- **Not tolerated:** a blank line *between* data rows (a sign of two files pasted
  together), comment lines, empty cells, decimal commas, non-finite numbers (``nan``,
  ``inf``), values beyond ``MAX_VALUE`` (1e9) in size, and rates derived by spline beyond
  it. Each is an error naming the line and, where there is one, the column.
- **Rates** missing from the file are derived per joint by the spline rules of
  :mod:`grmtool.trajectory.trajectory` (at least 4 rows needed; otherwise the error names
  the first missing rate column and the last row). The trajectory records which columns
  were derived in ``Trajectory.derived``.
- **Loads.** Missing load components are zero. ``load_force`` is None when none of
  ``load_fx/fy/fz`` is present, ``load_moment`` is None when none of
  ``load_mx/my/mz`` is present (so a file without load columns has both None).
- **Degrees** (``angle_unit="deg"``) apply to every angle column (positions, rates,
  accelerations; in actuator space the actuated joint angles), never to ``t`` or loads;
  they are converted to rad once, here.
- **Units in the header.** A column may name its unit in brackets: ``waist[deg]``,
  ``waist_d[deg/s]``, ``waist_dd[deg/s^2]`` (or ``rad``, ``rad/s``, ``rad/s^2``);
  ``t[s]``, ``load_fx[N]``, ``load_mx[N m]``. A declared angle unit wins over
  ``angle_unit`` for its column; any other unit is an error naming the column.
- **Degrees never guessed silently.** When a joint's angle column declares no unit and
  is read in radians, a joint angle beyond ±4π (two turns, ``MAX_PLAUSIBLE_ANGLE``) or a
  joint speed beyond 50 rad/s (``MAX_PLAUSIBLE_SPEED``, about 2900 deg/s: faster than the
  fastest robot joints) makes ``Trajectory.warnings`` say that the column looks like
  degrees and name ``--angle-unit deg``. The file is still read as told.
- **Actuator space** (``space="actuators"``): the angle columns are named after the
  actuators and hold actuated joint angles Q (rad) with optional ``_d``/``_dd``. Missing
  rates are derived in Q (the spline is linear in its data and A is constant, so this
  equals deriving in Theta when nothing is given, and keeps given Q rates exact), then
  Theta = A^{-T} Q for positions, velocities and accelerations alike (Q = A^T Theta,
  model.md Eq. 9; A is n x n, rows primary joints, columns actuators).
- **Speed.** After the header is checked, numbers are parsed by :func:`numpy.loadtxt`
  in blocks of 65 536 rows (about 1 s per million rows of ten columns); only a block
  that fails is re-scanned row by row with the :mod:`csv` module to locate the bad cell.
- **Writing** uses ``%.17g`` (exact float64 round trip), ``\\n`` line endings, UTF-8
  without BOM, columns ``t`` then per joint ``<j>, <j>_d, <j>_dd``, then the load
  columns of the loads that are not None.
"""
from __future__ import annotations

import csv
import difflib
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from grmtool.errors import OutputError, TrajectoryError
from grmtool.trajectory.trajectory import MIN_SPLINE_SAMPLES, Trajectory, fill_rates

__all__ = ["LOAD_COLUMNS", "read_trajectory_csv", "write_trajectory_csv", "valid_columns"]

#: Optional load columns (end-effector frame): force in N, then moment in N m.
LOAD_COLUMNS = ("load_fx", "load_fy", "load_fz", "load_mx", "load_my", "load_mz")

_BLOCK = 65536
ANGLE_UNITS = {"rad": 1.0, "deg": np.pi / 180.0}
#: |joint angle| (rad) and |joint speed| (rad/s) beyond which a column read in radians
#: looks like degrees: two turns, and about 2900 deg/s
MAX_PLAUSIBLE_ANGLE = 4 * np.pi
MAX_PLAUSIBLE_SPEED = 50.0
_HEADER_UNIT = re.compile(r"^(?P<name>[^\[\]]*?)\s*\[(?P<unit>[^\[\]]*)\]$")
_UNIT_SPELLINGS = {
    "": {"deg": "deg", "°": "deg", "rad": "rad"},
    "_d": {"deg/s": "deg", "°/s": "deg", "rad/s": "rad"},
    "_dd": {f"{a}/{s}": u for a, u in (("deg", "deg"), ("°", "deg"), ("rad", "rad"))
            for s in ("s^2", "s²", "s2", "s**2")},
}
#: Largest magnitude of a trajectory value, read or derived (SI; larger is a typo or a
#: unit, and would overflow to inf or NaN loads instead of an error).
MAX_VALUE = 1e9


def too_large(v: float) -> str:
    return (f"{v:g} is too large: trajectory values are at most {MAX_VALUE:g} in size (s, rad,"
            " rad/s, rad/s², N, N m); a wrong unit or a typo?")


def check_derived(t, vel, acc, has_vel, has_acc, coords, file, first_line,
                   parquet: bool = False) -> None:
    """Rates derived by spline must stay within MAX_VALUE: samples too close in time or a
    jump in position give huge or non-finite rates. ``first_line``: the file line (CSV)
    or the row (Parquet) of the first sample."""
    for arr, has, suffix, what in ((vel, has_vel, "_d", "rate"), (acc, has_acc, "_dd",
                                                                    "acceleration")):
        bad = ~(np.abs(arr) <= MAX_VALUE) & ~has
        if bad.any():
            r, j = np.unravel_index(int(np.argmax(bad)), bad.shape)
            row = f" (row {first_line + int(r)})" if parquet and first_line else ""
            raise TrajectoryError(
                f"the {what} derived by spline is {float(arr[r, j]):.3g} at t ="
                f" {float(t[r])!r}{row}: samples too close in time, or a jump in position;"
                f" give the column {coords[j] + suffix} or smooth the positions", file=file,
                key=coords[j] + suffix,
                line=first_line + int(r) if first_line and not parquet else None)
_SPACES = ("joints", "actuators")


# --------------------------------------------------------------------------- header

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


def _looks_numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _unknown_hint(name: str, valid: list[str], space: str, joint_names: Sequence[str],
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


def _strip_unit(name: str, coords: Sequence[str], file: str, lineno: int | None,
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
    names = [_strip_unit(n, coords, file, lineno, units) if n.endswith("]") else n
             for n in names]
    if names and all(_looks_numeric(n) for n in names if n) and any(names):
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
            hint = _unknown_hint(name, valid, space, joint_names, actuator_names)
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


# --------------------------------------------------------------------------- text and numbers

def _read_lines(path: Any, file: str) -> list[str]:
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise TrajectoryError(f"cannot read the trajectory file: {exc.strerror or exc}",
                              file=file) from None
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            text = raw.decode("utf-16")
        except UnicodeDecodeError as exc:
            raise TrajectoryError(f"is not valid UTF-16 text ({exc.reason})", file=file) from None
    else:
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            line = raw[:exc.start].count(b"\n") + 1
            raise TrajectoryError(f"is not UTF-8 text (byte 0x{raw[exc.start]:02x}); save it "
                                  f"as UTF-8 CSV", file=file, line=line) from None
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text.split("\n")


def is_blank(line: str) -> bool:
    return not line.strip(" \t,")


def _bad_cell(cell: str) -> str | None:
    """Why ``cell`` is not a number loadtxt would read, or None if it is one."""
    s = cell.strip()
    if not s:
        return "empty cell; every cell needs a number"
    try:
        if not s.isascii() or "_" in s:
            raise ValueError
        float(s)
    except ValueError:
        if "," in s and _looks_numeric(s.replace(",", ".", 1)):
            return f"'{s}' is not a number (use '.' as the decimal separator)"
        return f"'{s}' is not a number"
    return None


def _locate_bad_row(block: list[str], first_line: int, names: list[str], file: str) -> None:
    """Scan rows one by one and raise at the first bad one (slow path, errors only)."""
    k = len(names)
    for i, line in enumerate(block):
        lineno = first_line + i
        if not line.strip():
            raise TrajectoryError("blank line between data rows; delete it", file=file,
                                  line=lineno)
        try:
            cells = next(csv.reader([line]))
        except csv.Error as exc:
            raise TrajectoryError(f"cannot read the row: {exc}", file=file,
                                  line=lineno) from None
        if len(cells) != k:
            key = names[len(cells)] if len(cells) < k else None
            raise TrajectoryError(f"the row has {len(cells)} cells but the header has {k} "
                                  f"columns ({', '.join(names)})", file=file, key=key,
                                  line=lineno)
        for j, cell in enumerate(cells):
            why = _bad_cell(cell)
            if why is not None:
                raise TrajectoryError(why, file=file, key=names[j], line=lineno)


def parse_numbers(data: list[str], first_line: int, names: list[str], file: str) -> np.ndarray:
    """Parse the data rows (line ``first_line`` onwards) into an (M, k) float64 array."""
    k = len(names)
    m = len(data)
    out = np.empty((m, k), dtype=np.float64)
    for start in range(0, m, _BLOCK):
        block = data[start:start + _BLOCK]
        reason = ""
        try:
            if "" in block:  # loadtxt skips empty lines, which would shift the rows
                raise ValueError("blank line")
            values = np.loadtxt(block, delimiter=",", dtype=np.float64, comments=None,
                                ndmin=2, quotechar='"')
            ok = values.shape == (len(block), k)
        except ValueError as exc:
            ok, reason = False, str(exc)
        if not ok:
            _locate_bad_row(block, first_line + start, names, file)
            raise TrajectoryError(f"cannot parse lines {first_line + start} to "
                                  f"{first_line + start + len(block) - 1}: {reason}",
                                  file=file, line=first_line + start)
        out[start:start + len(block)] = values
    return out


# --------------------------------------------------------------------------- reading

def read_trajectory_csv(path: str | os.PathLike[str], joint_names: Sequence[str], *,
                        angle_unit: str = "rad", space: str = "joints",
                        actuator_names: Sequence[str] | None = None,
                        structure_matrix: np.ndarray | None = None) -> Trajectory:
    """Read a trajectory CSV file.

    Parameters
    ----------
    path : the CSV file.
    joint_names : the n primary joints in chain order (columns of ``theta``).
    angle_unit : ``"rad"`` or ``"deg"`` for all angle columns (not t, not loads).
    space : ``"joints"`` (columns named after the primary joints, Theta) or
        ``"actuators"`` (columns named after the actuators, actuated joint angles Q).
    actuator_names : the n actuators in the order of the columns of A (actuator space).
    structure_matrix : A, (n, n), Q = A^T Theta (actuator space).

    Returns
    -------
    Trajectory with t (N,), theta/theta_d/theta_dd (N, n) in rad, rad/s, rad/s²,
    ``source`` = the path.

    Raises
    ------
    TrajectoryError : with ``file``, ``key`` (column) and ``line`` (1-based, header = 1)
        wherever they apply; see the module docstring.
    ValueError : inconsistent arguments (a programming error, not a user error).
    """
    file = str(path)
    joint_names = list(joint_names)
    n = len(joint_names)
    if n < 1:
        raise ValueError("joint_names must name at least one primary joint")
    if angle_unit not in ANGLE_UNITS:
        raise TrajectoryError(f"unknown angle unit '{angle_unit}'; use 'rad' or 'deg'",
                              file=file, key="angle_unit")
    if space not in _SPACES:
        raise TrajectoryError(f"unknown trajectory space '{space}'; use 'joints' or "
                              f"'actuators'", file=file, key="space")
    a_matrix = None
    if space == "actuators":
        if actuator_names is None or structure_matrix is None:
            raise ValueError("space='actuators' needs actuator_names and structure_matrix")
        coords = list(actuator_names)
        a_matrix = np.asarray(structure_matrix, dtype=np.float64)
        if len(coords) != n or a_matrix.shape != (n, n):
            raise ValueError(f"need {n} actuator names and an ({n}, {n}) structure matrix, got "
                             f"{len(coords)} and {a_matrix.shape}")
        what = "actuator"
    else:
        coords = joint_names
        what = "joint"
    valid = check_names(coords, what, file)
    required = ["t", *coords]

    lines = _read_lines(path, file)
    while lines and is_blank(lines[-1]):
        lines.pop()
    first = 0
    while first < len(lines) and not lines[first].strip():
        first += 1
    if first >= len(lines):
        raise TrajectoryError(f"the file is empty; it needs a header ({','.join(required)}) "
                              f"and at least one row", file=file, line=1)
    header_line = first + 1
    units: dict[str, str] = {}
    names = parse_header(lines[first], header_line, file, valid, required, space,
                          joint_names, actuator_names, units)
    data = lines[first + 1:]
    m = len(data)
    if m == 0:
        raise TrajectoryError("the file has a header but no data rows", file=file,
                              line=header_line + 1)
    table = parse_numbers(data, header_line + 1, names, file)

    bad = ~np.isfinite(table)
    if bad.any():
        r, c = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise TrajectoryError(f"{float(table[r, c])!r} is not a finite number", file=file,
                              key=names[c], line=header_line + 1 + int(r))
    big = np.abs(table) > MAX_VALUE
    if big.any():
        r, c = np.unravel_index(int(np.argmax(big)), big.shape)
        raise TrajectoryError(too_large(float(table[r, c])), file=file, key=names[c],
                              line=header_line + 1 + int(r))
    col = {name: i for i, name in enumerate(names)}
    t = table[:, col["t"]]
    if m > 1:
        steps = np.diff(t) <= 0.0
        if steps.any():
            i = int(np.argmax(steps)) + 1
            lineno = header_line + 1 + i
            what_t = "repeats" if t[i] == t[i - 1] else "is not greater than"
            raise TrajectoryError(f"t = {float(t[i])!r} {what_t} t = {float(t[i - 1])!r} on "
                                  f"line {lineno - 1}; t must be strictly increasing",
                                  file=file, key="t", line=lineno)

    scale = 1.0
    apply_column_units(table, names, units, angle_unit)
    pos = np.empty((m, n))
    vel = np.zeros((m, n))
    acc = np.zeros((m, n))
    has_vel = np.zeros(n, dtype=bool)
    has_acc = np.zeros(n, dtype=bool)
    missing: list[str] = []
    for j, c in enumerate(coords):
        pos[:, j] = table[:, col[c]]
        for suffix, arr, has in (("_d", vel, has_vel), ("_dd", acc, has_acc)):
            if c + suffix in col:
                arr[:, j] = table[:, col[c + suffix]]
                has[j] = True
            else:
                missing.append(c + suffix)
    if scale != 1.0:
        pos *= scale
        vel *= scale
        acc *= scale
    if missing:
        if m < MIN_SPLINE_SAMPLES:
            raise TrajectoryError(
                f"column '{missing[0]}' is missing, and deriving it by spline needs at least "
                f"{MIN_SPLINE_SAMPLES} rows; the file has {m}. Add rows, or give the columns "
                f"{', '.join(missing)}", file=file, key=missing[0], line=header_line + m)
        vel, acc = fill_rates(t, pos, vel, acc, has_vel, has_acc)
        check_derived(t, vel, acc, has_vel, has_acc, coords, file, header_line + 1)

    if a_matrix is not None:
        cond = np.linalg.cond(a_matrix)
        if not np.isfinite(cond) or cond > 1e12:
            raise TrajectoryError(f"the structure matrix is singular (condition number "
                                  f"{cond:.3g}); actuated joint angles cannot be converted",
                                  file=file, key="space")
        a_t = a_matrix.T  # Q = A^T Theta  =>  Theta = A^-T Q, row-wise
        pos, vel, acc = (np.linalg.solve(a_t, x.T).T for x in (pos, vel, acc))

    loads = load_arrays(table, col)
    check = DegreeCheck(coords, units, angle_unit, space, joint_names)
    check.add(t, pos, vel)

    return Trajectory(t=np.ascontiguousarray(t), theta=pos, theta_d=vel, theta_dd=acc,
                      load_force=loads[0], load_moment=loads[1],
                      rates_derived=bool(missing), source=file, derived=tuple(missing),
                      warnings=check.warnings(file))


def apply_column_units(table: np.ndarray, names: list[str], units: dict[str, str],
                       angle_unit: str) -> None:
    """Convert the angle columns of ``table`` to rad (rad/s, rad/s²) in place: each by
    the unit its header declares, else by ``angle_unit``."""
    for i, name in enumerate(names):
        if name == "t" or name in LOAD_COLUMNS:
            continue
        factor = ANGLE_UNITS[units.get(name, angle_unit)]
        if factor != 1.0:
            table[:, i] *= factor


class DegreeCheck:
    """Whether joint angles read in radians look like degrees (see the module docstring):
    fed chunk by chunk with the joint angles (rad) and speeds (rad/s)."""

    def __init__(self, coords, units: dict[str, str], angle_unit: str, space: str,
                 joint_names):
        self.coords = list(coords)
        self.space = space
        self.joint_names = list(joint_names)
        # the joints read in radians with no unit declared for them
        undeclared = [c not in units for c in self.coords]
        if angle_unit != "rad":
            self.checked = np.zeros(len(self.coords), dtype=bool)
        elif space == "joints":
            self.checked = np.array(undeclared, dtype=bool)
        else:   # each joint angle mixes every actuator column
            self.checked = np.full(len(self.joint_names), all(undeclared), dtype=bool)
        n = len(self.checked)
        self.max_angle = np.zeros(n)
        self.max_speed = np.zeros(n)

    def add(self, t, theta: np.ndarray, theta_d: np.ndarray) -> None:
        if not self.checked.any() or theta.shape[0] == 0:
            return
        self.max_angle = np.maximum(self.max_angle, np.abs(theta).max(axis=0))
        self.max_speed = np.maximum(self.max_speed, np.abs(theta_d).max(axis=0))

    def warnings(self, file: str) -> tuple[str, ...]:
        far = self.checked & (self.max_angle > MAX_PLAUSIBLE_ANGLE)
        fast = self.checked & (self.max_speed > MAX_PLAUSIBLE_SPEED)
        flagged = np.nonzero(far | fast)[0]
        if flagged.size == 0:
            return ()
        names = self.coords if self.space == "joints" else self.joint_names
        parts = []
        for j in flagged:
            what = []
            if far[j]:
                what.append(f"|angle| up to {self.max_angle[j]:.4g} rad")
            if fast[j]:
                what.append(f"speed up to {self.max_speed[j]:.4g} rad/s")
            parts.append(f"{names[j]}: {', '.join(what)}")
        if self.space == "joints":
            cols = [names[j] for j in flagged]
            which = (f"column{'s' if len(cols) > 1 else ''} "
                     + ", ".join(f"'{c}'" for c in cols))
            header = f"{cols[0]}[deg]"
        else:
            which = "the actuator columns (joint " + ", ".join(names[j] for j in flagged) + ")"
            header = f"{self.coords[0]}[deg]"
        return (f"{file}: {which} read in radians look like degrees ({'; '.join(parts)}):"
                f" no robot joint goes beyond ±4π (two turns) or turns faster than"
                f" {MAX_PLAUSIBLE_SPEED:g} rad/s; if the angles are in degrees, give"
                f" --angle-unit deg (or declare the unit in the header, e.g. {header})",)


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


# --------------------------------------------------------------------------- writing

def write_trajectory_csv(traj: Trajectory, path: str | os.PathLike[str],
                         joint_names: Sequence[str]) -> None:
    """Write ``traj`` as a trajectory CSV file (rad, rad/s, rad/s², N, N m; ``%.17g``).

    Columns: ``t``, then per joint ``<j>, <j>_d, <j>_dd``, then ``load_fx..fz`` if
    ``load_force`` is not None and ``load_mx..mz`` if ``load_moment`` is not None.
    Reading the file back gives the same numbers bit for bit.
    """
    joint_names = list(joint_names)
    if len(joint_names) != traj.n_joints:
        raise ValueError(f"{len(joint_names)} joint names for a trajectory of "
                         f"{traj.n_joints} joints")
    header = ["t"]
    columns = [traj.t[:, None]]
    for j, name in enumerate(joint_names):
        header += [name, f"{name}_d", f"{name}_dd"]
        columns += [traj.theta[:, j:j + 1], traj.theta_d[:, j:j + 1], traj.theta_dd[:, j:j + 1]]
    if traj.load_force is not None:
        header += LOAD_COLUMNS[:3]
        columns.append(traj.load_force)
    if traj.load_moment is not None:
        header += LOAD_COLUMNS[3:]
        columns.append(traj.load_moment)
    table = np.hstack(columns)
    row = ",".join(["%.17g"] * table.shape[1]) + "\n"
    try:
        with open(path, "w", encoding="utf-8", newline="") as fh:
            csv.writer(fh, lineterminator="\n").writerow(header)
            for start in range(0, table.shape[0], _BLOCK):
                block = table[start:start + _BLOCK]
                fh.write((row * block.shape[0]) % tuple(block.ravel().tolist()))
    except OSError as exc:
        raise OutputError(f"cannot write the trajectory file: {exc.strerror or exc}",
                          file=str(path)) from None
