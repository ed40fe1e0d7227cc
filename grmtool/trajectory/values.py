"""Checks of a trajectory's values: finite, within ``MAX_VALUE``, ``t`` strictly
increasing, rates derived by spline within range, and angles read in radians that look
like degrees (:class:`DegreeCheck`). Errors name the file, the column and the line (CSV)
or the row (Parquet)."""
from __future__ import annotations

import numpy as np

from grmtool.errors import TrajectoryError

#: |joint angle| (rad) and |joint speed| (rad/s) beyond which a column read in radians
#: looks like degrees: two turns, and about 2900 deg/s
MAX_PLAUSIBLE_ANGLE = 4 * np.pi
MAX_PLAUSIBLE_SPEED = 50.0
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


def check_table(table, names, first_line, file, t_prev, parquet: bool) -> None:
    """A chunk's raw (rows, columns) table: finite, within MAX_VALUE, t strictly increasing
    (also from ``t_prev``, the last t of the chunk before). ``first_line``: the file line
    (CSV) or the row (Parquet) of its first row."""
    where = (lambda r: None) if parquet else (lambda r: first_line + r)
    row_word = (lambda r: f" (row {first_line + r})") if parquet else (lambda r: "")
    if not within_range(table):        # else: no cell to name, one pass per column
        _check_cells(np.asarray(table), names, file, where, row_word)
    t = table[:, names.index("t")]
    full = t if t_prev is None else np.concatenate([[t_prev], t])
    steps = np.diff(full) <= 0.0
    if steps.any():
        i = int(np.argmax(steps)) + 1
        r = i - (0 if t_prev is None else 1)
        what = "repeats" if full[i] == full[i - 1] else "is not greater than"
        raise TrajectoryError(f"t = {float(full[i])!r} {what} the previous t = "
                              f"{float(full[i - 1])!r}{row_word(r)}; t must be strictly increasing",
                              file=file, key="t", line=where(r))


def within_range(table) -> bool:
    """Every cell of the (rows, columns) ``table`` finite and at most MAX_VALUE in size:
    a column's largest and smallest value (NaN propagates into both), column by column
    (contiguous in a column-major table) with no temporary array."""
    if table.shape[0] == 0:
        return True
    for i in range(table.shape[1]):
        col = table[:, i]
        if not (col.max() <= MAX_VALUE and col.min() >= -MAX_VALUE):
            return False
    return True


def _check_cells(table, names, file, where, row_word) -> None:
    """The first cell (row by row, then column by column) not finite, else the first too
    large: its error."""
    bad = ~np.isfinite(table)
    if bad.any():
        r, c = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise TrajectoryError(f"{float(table[r, c])!r} is not a finite number{row_word(int(r))}",
                              file=file, key=names[c], line=where(int(r)))
    big = np.abs(table) > MAX_VALUE
    if big.any():
        r, c = np.unravel_index(int(np.argmax(big)), big.shape)
        raise TrajectoryError(too_large(float(table[r, c])) + row_word(int(r)), file=file,
                              key=names[c], line=where(int(r)))


def largest_magnitudes(x: np.ndarray) -> np.ndarray:
    """``np.abs(x).max(axis=0)`` of a non-empty (N, n) array, column by column (max and
    -min of each: no temporary array; five times faster for a C-ordered (N, 3) array)."""
    return np.array([max(x[:, j].max(), -x[:, j].min()) for j in range(x.shape[1])],
                    dtype=np.float64)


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
        self.max_angle = np.maximum(self.max_angle, largest_magnitudes(theta))
        self.max_speed = np.maximum(self.max_speed, largest_magnitudes(theta_d))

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
