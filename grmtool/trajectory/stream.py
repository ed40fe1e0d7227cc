"""Reading a trajectory file in chunks (bounded memory), and whole.

:func:`iter_trajectory` yields :class:`Trajectory` chunks of at most ``chunk_rows``
samples from a CSV file (the rules and messages of :mod:`grmtool.trajectory.csvio`) or a
Parquet file (columns named as in the CSV; needs pyarrow). Missing rates are derived by
the not-a-knot cubic spline on overlapping windows: each chunk is splined together
with ``HALO`` samples on either side, and since the influence of a spline's end
conditions decays by a factor of about 2 - √3 ≈ 0.27 per sample, the rates equal those of
one global spline to round-off (0.27⁶⁴ ≈ 1e-37). :func:`read_trajectory` is the chunks
joined: the one reader of a whole file (:func:`~grmtool.trajectory.csvio.read_trajectory_csv`
is it, for a CSV file, in one chunk: one global spline).

The pieces: :mod:`~grmtool.trajectory.columns` (header, units, column groups),
:mod:`~grmtool.trajectory.csvtext` (the text of a CSV file, chunk by chunk),
:mod:`~grmtool.trajectory.values` (finite, in range, t increasing; degrees).
"""
from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator, Sequence

import numpy as np

from grmtool.errors import TrajectoryError
from grmtool.trajectory.columns import (ANGLE_UNITS, apply_column_units, check_names,
                                        load_arrays, parse_header)
from grmtool.trajectory.csvtext import MAX_LINE_CHARS, csv_tables
from grmtool.trajectory.trajectory import MIN_SPLINE_SAMPLES, Trajectory, fill_rates
from grmtool.trajectory.values import DegreeCheck, check_derived, check_table

HALO = 64
CHUNK_ROWS = 200_000
SPACES = ("joints", "actuators")

__all__ = ["iter_trajectory", "read_trajectory", "trajectory_format", "CHUNK_ROWS", "HALO",
           "MAX_LINE_CHARS"]


def trajectory_format(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """'csv' or 'parquet', from ``fmt`` or the file name's ending."""
    if fmt:
        if fmt not in ("csv", "parquet"):
            raise TrajectoryError(f"unknown format '{fmt}'; use csv or parquet", key="--format")
        return fmt
    return "parquet" if str(path).lower().endswith((".parquet", ".pq")) else "csv"


def parquet_tables(path, file: str, valid, required, space, joint_names, actuator_names,
                    chunk_rows: int, units: dict | None = None):
    try:
        import pyarrow.parquet as pq
    except ImportError:
        raise TrajectoryError("reading Parquet needs pyarrow: pip install 'grmtool[parquet]'",
                              file=file, key="--format") from None
    try:
        # pre_buffer=False: pyarrow's default reads each row group's column chunks ahead
        # into one buffer per batch, whose memory (huge pages) is zeroed by the kernel on
        # every fault: reading 10⁷ samples cost 4.6 s of system time that way, 0.25 s
        # without (docs/performance.md); the values read are the same
        pf = pq.ParquetFile(path, pre_buffer=False)
    except (OSError, ValueError) as exc:
        raise TrajectoryError(f"cannot read the file as Parquet ({exc})", file=file) from None
    names = list(pf.schema_arrow.names)
    # a Parquet file has no lines: errors name the column, and the row where there is one
    clean = parse_header(",".join('"' + n.replace('"', '""') + '"' for n in names), None, file,
                          valid, required, space, joint_names, actuator_names, units)
    import pyarrow.types as pat
    for name, field in zip(names, pf.schema_arrow):
        if not (pat.is_floating(field.type) or pat.is_integer(field.type)
                or pat.is_decimal(field.type)):
            raise TrajectoryError(f"the column holds {field.type} values, not numbers; store"
                                  " it as float64", file=file, key=name)
    row = 0
    for batch in pf.iter_batches(batch_size=chunk_rows or max(1, pf.metadata.num_rows),
                                 columns=names):
        arrays = []
        for i, name in enumerate(names):
            column = batch.column(i)
            if column.null_count:
                r = int(np.argmax(column.is_null().to_numpy(zero_copy_only=False)))
                raise TrajectoryError(f"empty (null) cell (row {row + r + 1}); every cell"
                                      " needs a number", file=file, key=name)
            # float64 without nulls: a view of the decoded batch, not a copy
            arrays.append(column.to_numpy(zero_copy_only=False).astype(np.float64, copy=False))
        yield clean, row + 1, Columns(arrays)
        row += batch.num_rows
    if row == 0:
        raise TrajectoryError("the file has no rows", file=file)


class Columns:
    """A chunk's (rows, columns) table as its columns, 1-D float64 arrays (a Parquet
    batch's decoded columns, read-only): indexed as ``table[rows, i]`` like an array (a
    column replaced by ``table[:, i] = values``), ``np.asarray(table)`` the whole table
    (only for an error's cell search). The table is read once, by :func:`_split`, into
    the trajectory's arrays: no copy of the table in between."""

    def __init__(self, arrays: list[np.ndarray]):
        self.arrays = arrays
        self.shape = (len(arrays[0]) if arrays else 0, len(arrays))

    def __getitem__(self, key):
        rows, i = key
        return self.arrays[i][rows]

    def __setitem__(self, key, values) -> None:
        rows, i = key
        if rows != slice(None):
            raise IndexError("a column is replaced whole")
        self.arrays[i] = np.asarray(values, dtype=np.float64)

    def __array__(self, dtype=None, copy=None):
        return np.column_stack(self.arrays).astype(dtype or np.float64, copy=False)


def _split(table, names, coords, scale):
    col = {name: i for i, name in enumerate(names)}
    m, n = table.shape[0], len(coords)
    pos = np.empty((m, n))
    vel = np.zeros((m, n))
    acc = np.zeros((m, n))
    has_vel = np.zeros(n, dtype=bool)
    has_acc = np.zeros(n, dtype=bool)
    for j, c in enumerate(coords):
        pos[:, j] = table[:, col[c]]
        if c + "_d" in col:
            vel[:, j] = table[:, col[c + "_d"]]
            has_vel[j] = True
        if c + "_dd" in col:
            acc[:, j] = table[:, col[c + "_dd"]]
            has_acc[j] = True
    if scale != 1.0:
        pos *= scale
        vel *= scale
        acc *= scale
    loads = load_arrays(table, col)
    missing = [c + sfx for c in coords for sfx in ("_d", "_dd") if c + sfx not in col]
    return table[:, col["t"]].copy(), pos, vel, acc, has_vel, has_acc, loads, missing


def coordinates(joint_names: Sequence[str], angle_unit: str, space: str,
                actuator_names: Sequence[str] | None, structure_matrix, file: str):
    """The coordinates the angle columns are named after, what they are ("joint" or
    "actuator") and A^T (actuator space, Theta = A^-T Q) or None; checks the arguments
    (ValueError: a programming error; TrajectoryError: a user's choice)."""
    joint_names = list(joint_names)
    n = len(joint_names)
    if n < 1:
        raise ValueError("joint_names must name at least one primary joint")
    if angle_unit not in ANGLE_UNITS:
        raise TrajectoryError(f"unknown angle unit '{angle_unit}'; use 'rad' or 'deg'",
                              file=file, key="angle_unit")
    if space not in SPACES:
        raise TrajectoryError(f"unknown trajectory space '{space}'; use 'joints' or"
                              " 'actuators'", file=file, key="space")
    if space == "joints":
        return joint_names, "joint", None
    if actuator_names is None or structure_matrix is None:
        raise ValueError("space='actuators' needs actuator_names and structure_matrix")
    coords = list(actuator_names)
    a_matrix = np.asarray(structure_matrix, dtype=np.float64)
    if len(coords) != n or a_matrix.shape != (n, n):
        raise ValueError(f"need {n} actuator names and an ({n}, {n}) structure matrix, got "
                         f"{len(coords)} and {a_matrix.shape}")
    cond = np.linalg.cond(a_matrix)
    if not np.isfinite(cond) or cond > 1e12:
        raise TrajectoryError(f"the structure matrix is singular (condition number"
                              f" {cond:.3g}); actuated joint angles cannot be converted",
                              file=file, key="space")
    return coords, "actuator", a_matrix.T


def iter_trajectory(path: str | os.PathLike[str], joint_names: Sequence[str], *,
                    fmt: str | None = None, angle_unit: str = "rad", space: str = "joints",
                    actuator_names: Sequence[str] | None = None,
                    structure_matrix: np.ndarray | None = None,
                    chunk_rows: int | None = CHUNK_ROWS) -> Iterator[Trajectory]:
    """Yield the trajectory in chunks (each a :class:`Trajectory`, rad, SI) of at most
    ``chunk_rows`` rows (None: the whole file in one chunk); the last chunk holds the
    warnings of the whole file. :func:`read_trajectory` joins them."""
    file = str(path)
    joint_names = list(joint_names)
    coords, what, a_t = coordinates(joint_names, angle_unit, space, actuator_names,
                                    structure_matrix, file)
    valid = check_names(coords, what, file)
    required = ["t", *coords]
    kind = trajectory_format(path, fmt)
    units: dict[str, str] = {}
    rows = None if chunk_rows is None else max(chunk_rows, HALO)
    source = (parquet_tables if kind == "parquet" else csv_tables)(
        path, file, valid, required, space, joint_names, actuator_names, rows, units)
    scale = 1.0       # each angle column is converted by apply_column_units
    check = None

    def to_theta(x):
        return x if a_t is None else np.linalg.solve(a_t, x.T).T

    t_prev = None
    pending = None        # the chunk waiting for its right-hand halo
    tail = None           # (t, pos, vel) of the last HALO rows before ``pending``
    for names, first, table in source:
        check_table(table, names, first, file, t_prev, kind == "parquet")
        t_prev = float(table[-1, names.index("t")])
        if check is None:          # the header is read: the declared units are known
            check = DegreeCheck(coords, units, angle_unit, space, joint_names)
        apply_column_units(table, names, units, angle_unit)
        chunk = _split(table, names, coords, scale) + (first,)
        if pending is not None:
            out = _finish(pending, tail, chunk, to_theta, file, coords, kind == "parquet")
            check.add(out.t, out.theta, out.theta_d)
            yield out
            tail = _tail(pending, tail)
        pending = chunk
    if pending is not None:
        out = _finish(pending, tail, None, to_theta, file, coords, kind == "parquet")
        check.add(out.t, out.theta, out.theta_d)
        yield dataclasses.replace(out, warnings=check.warnings(file))


def read_trajectory(path: str | os.PathLike[str], joint_names: Sequence[str], *,
                    fmt: str | None = None, angle_unit: str = "rad", space: str = "joints",
                    actuator_names: Sequence[str] | None = None,
                    structure_matrix: np.ndarray | None = None,
                    chunk_rows: int | None = CHUNK_ROWS) -> Trajectory:
    """A trajectory file (CSV or Parquet) read whole: the chunks of
    :func:`iter_trajectory` joined (``chunk_rows=None``: read in one chunk)."""
    parts = list(iter_trajectory(path, joint_names, fmt=fmt, angle_unit=angle_unit,
                                 space=space, actuator_names=actuator_names,
                                 structure_matrix=structure_matrix, chunk_rows=chunk_rows))
    if len(parts) == 1:
        return parts[0]

    def cat(name):
        arrays = [getattr(p, name) for p in parts]
        return None if arrays[0] is None else np.concatenate(arrays)
    last = parts[-1]
    return Trajectory(t=cat("t"), theta=cat("theta"), theta_d=cat("theta_d"),
                      theta_dd=cat("theta_dd"), load_force=cat("load_force"),
                      load_moment=cat("load_moment"),
                      rates_derived=any(p.rates_derived for p in parts), source=last.source,
                      derived=tuple(dict.fromkeys(d for p in parts for d in p.derived)),
                      warnings=last.warnings)


def _tail(chunk, tail):
    t, pos, vel = chunk[0], chunk[1], chunk[2]
    if tail is not None and len(t) < HALO:
        t = np.concatenate([tail[0], t])
        pos = np.concatenate([tail[1], pos])
        vel = np.concatenate([tail[2], vel])
    return t[-HALO:], pos[-HALO:], vel[-HALO:]


def _finish(chunk, tail, nxt, to_theta, file, coords, parquet) -> Trajectory:
    t, pos, vel, acc, has_vel, has_acc, loads, missing_names, first = chunk
    missing = bool(missing_names)
    if missing:
        parts_t, parts_p, parts_v = [t], [pos], [vel]
        lo = 0
        if tail is not None:
            parts_t.insert(0, tail[0]); parts_p.insert(0, tail[1]); parts_v.insert(0, tail[2])
            lo = len(tail[0])
        if nxt is not None:
            k = min(HALO, len(nxt[0]))
            parts_t.append(nxt[0][:k]); parts_p.append(nxt[1][:k]); parts_v.append(nxt[2][:k])
        wt, wp, wv = (np.concatenate(p) for p in (parts_t, parts_p, parts_v))
        if len(wt) < MIN_SPLINE_SAMPLES:
            raise TrajectoryError(
                f"column '{missing_names[0]}' is missing, and deriving it by spline needs at"
                f" least {MIN_SPLINE_SAMPLES} rows; the file has {len(wt)}. Add rows, or give"
                f" the columns {', '.join(missing_names)}", file=file, key=missing_names[0],
                line=first + len(t) - 1 if first and not parquet else None)
        wa = np.zeros_like(wp)
        wv, wa = fill_rates(wt, wp, wv, wa, has_vel, has_acc)
        sl = slice(lo, lo + len(t))
        check_derived(t, wv[sl], wa[sl], has_vel, has_acc, coords, file, first, parquet)
        vel = np.where(has_vel, vel, wv[sl])
        acc = np.where(has_acc, acc, wa[sl])
    return Trajectory(t=t, theta=to_theta(pos), theta_d=to_theta(vel), theta_dd=to_theta(acc),
                      load_force=loads[0], load_moment=loads[1], rates_derived=bool(missing),
                      source=file, derived=tuple(missing_names))
