"""Reading a trajectory in chunks, for long duty cycles with bounded memory.

:func:`iter_trajectory` yields :class:`Trajectory` chunks of at most ``chunk_rows``
samples from a CSV file (same rules and messages as :func:`read_trajectory_csv`) or a
Parquet file (columns named as in the CSV; needs pyarrow). Missing rates are derived by
the same not-a-knot cubic spline on overlapping windows: each chunk is splined together
with ``HALO`` samples on either side, and since the influence of a spline's end
conditions decays by a factor of about 2 - √3 ≈ 0.27 per sample, the rates equal those of
one global spline to round-off (0.27⁶⁴ ≈ 1e-37).
"""
from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from grmtool.errors import TrajectoryError
from grmtool.trajectory.csvio import (LOAD_COLUMNS, MAX_VALUE, ANGLE_UNITS, check_derived, load_arrays,
                                      check_names, is_blank, parse_header, parse_numbers,
                                      too_large, DegreeCheck, apply_column_units)
from grmtool.trajectory.trajectory import MIN_SPLINE_SAMPLES, Trajectory, fill_rates

HALO = 64
CHUNK_ROWS = 200_000
#: Longest line of a CSV trajectory: a row of 3n + 7 numbers is a few hundred characters;
#: a far longer line is not a trajectory row (and parsing it would take seconds and GBs).
MAX_LINE_CHARS = 100_000

__all__ = ["iter_trajectory", "trajectory_format", "CHUNK_ROWS", "HALO"]


def trajectory_format(path: str | os.PathLike[str], fmt: str | None = None) -> str:
    """'csv' or 'parquet', from ``fmt`` or the file name's ending."""
    if fmt:
        if fmt not in ("csv", "parquet"):
            raise TrajectoryError(f"unknown format '{fmt}'; use csv or parquet", key="--format")
        return fmt
    return "parquet" if str(path).lower().endswith((".parquet", ".pq")) else "csv"


# ------------------------------------------------------------------ raw tables
def _csv_tables(path, file: str, valid, required, space, joint_names, actuator_names,
                chunk_rows: int, units: dict | None = None) -> Iterator[tuple[list[str], int, np.ndarray]]:
    """Yield (column names, first line number, (rows, k) table) chunks of a CSV file."""
    try:
        with open(path, "rb") as fb:
            bom = fb.read(2)
    except OSError as exc:
        raise TrajectoryError(f"cannot read the trajectory file: {exc.strerror or exc}",
                              file=file) from None
    encoding = "utf-16" if bom in (b"\xff\xfe", b"\xfe\xff") else "utf-8-sig"
    try:
        fh = open(path, encoding=encoding, newline=None)
    except OSError as exc:
        raise TrajectoryError(f"cannot read the trajectory file: {exc.strerror or exc}",
                              file=file) from None
    with fh:
        lineno = 0
        header = None
        try:
            for raw in fh:
                lineno += 1
                if raw.strip():
                    header = raw.rstrip("\n")
                    break
        except UnicodeDecodeError as exc:
            raise _not_utf8(path, file, exc) from None
        if header is None:
            raise TrajectoryError(f"the file is empty; it needs a header ({','.join(required)})"
                                  " and at least one row", file=file, line=1)
        if len(header) > MAX_LINE_CHARS:
            raise _long_line(len(header), file, lineno)
        names = parse_header(header, lineno, file, valid, required, space, joint_names,
                              actuator_names, units)
        block: list[str] = []
        first = lineno + 1
        blank_at = None
        any_rows = False
        try:
            for raw in fh:
                lineno += 1
                line = raw.rstrip("\n")
                if len(line) > MAX_LINE_CHARS:
                    raise _long_line(len(line), file, lineno)
                if is_blank(line):
                    if blank_at is None:
                        blank_at = lineno
                    continue
                if blank_at is not None:
                    raise TrajectoryError("blank line between data rows; delete it", file=file,
                                          line=blank_at)
                block.append(line)
                if len(block) >= chunk_rows:
                    yield names, first, parse_numbers(block, first, names, file)
                    any_rows = True
                    first = lineno + 1
                    block = []
        except UnicodeDecodeError as exc:
            raise _not_utf8(path, file, exc) from None
        if block:
            yield names, first, parse_numbers(block, first, names, file)
            any_rows = True
        if not any_rows:
            raise TrajectoryError("the file has a header but no data rows", file=file,
                                  line=(blank_at or lineno + 1))


def _not_utf8(path, file: str, exc: UnicodeDecodeError) -> TrajectoryError:
    """The error for a file that is not UTF-8, at the line of its first bad byte (text
    mode decodes ahead of the lines read, so the line is found again, byte-wise)."""
    if exc.encoding.replace("-", "").lower().startswith("utf16"):
        return TrajectoryError(f"is not valid UTF-16 text ({exc.reason})", file=file)
    with open(path, "rb") as fb:
        for lineno, raw in enumerate(fb, 1):
            try:
                raw.decode("utf-8")
            except UnicodeDecodeError as bad:
                return TrajectoryError(f"is not UTF-8 text (byte 0x{raw[bad.start]:02x}); save"
                                       " it as UTF-8 CSV", file=file, line=lineno)
    return TrajectoryError(f"is not UTF-8 text ({exc.reason}); save it as UTF-8 CSV", file=file)


def _long_line(length: int, file: str, lineno: int) -> TrajectoryError:
    return TrajectoryError(f"the line is {length} characters long, more than the"
                           f" {MAX_LINE_CHARS} of any trajectory row; is this a CSV file"
                           " with one row per line?", file=file, line=lineno)


def _parquet_tables(path, file: str, valid, required, space, joint_names, actuator_names,
                    chunk_rows: int, units: dict | None = None):
    try:
        import pyarrow.parquet as pq
    except ImportError:
        raise TrajectoryError("reading Parquet needs pyarrow: pip install 'grmtool[parquet]'",
                              file=file, key="--format") from None
    try:
        pf = pq.ParquetFile(path)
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
    for batch in pf.iter_batches(batch_size=chunk_rows, columns=names):
        table = np.empty((batch.num_rows, len(names)))
        for i, name in enumerate(names):
            column = batch.column(i)
            if column.null_count:
                r = int(np.argmax(column.is_null().to_numpy(zero_copy_only=False)))
                raise TrajectoryError(f"empty (null) cell (row {row + r + 1}); every cell"
                                      " needs a number", file=file, key=name)
            table[:, i] = column.to_numpy(zero_copy_only=False).astype(np.float64)
        yield clean, row + 1, table
        row += batch.num_rows
    if row == 0:
        raise TrajectoryError("the file has no rows", file=file)


# ------------------------------------------------------------------ chunks
def _check_table(table, names, first_line, file, t_prev, parquet: bool):
    bad = ~np.isfinite(table)
    where = (lambda r: None) if parquet else (lambda r: first_line + r)
    row_word = (lambda r: f" (row {first_line + r})") if parquet else (lambda r: "")
    if bad.any():
        r, c = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise TrajectoryError(f"{float(table[r, c])!r} is not a finite number{row_word(int(r))}",
                              file=file, key=names[c], line=where(int(r)))
    big = np.abs(table) > MAX_VALUE
    if big.any():
        r, c = np.unravel_index(int(np.argmax(big)), big.shape)
        raise TrajectoryError(too_large(float(table[r, c])) + row_word(int(r)), file=file,
                              key=names[c], line=where(int(r)))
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


def iter_trajectory(path: str | os.PathLike[str], joint_names: Sequence[str], *,
                    fmt: str | None = None, angle_unit: str = "rad", space: str = "joints",
                    actuator_names: Sequence[str] | None = None,
                    structure_matrix: np.ndarray | None = None,
                    chunk_rows: int = CHUNK_ROWS) -> Iterator[Trajectory]:
    """Yield the trajectory in chunks (each a :class:`Trajectory`, rad, SI). The chunks
    concatenate to what :func:`read_trajectory_csv` returns for the whole file."""
    file = str(path)
    joint_names = list(joint_names)
    if angle_unit not in ANGLE_UNITS:
        raise TrajectoryError(f"unknown angle unit '{angle_unit}'; use 'rad' or 'deg'",
                              file=file, key="angle_unit")
    a_t = None
    if space == "actuators":
        coords, what = list(actuator_names), "actuator"
        a_t = np.asarray(structure_matrix, dtype=np.float64).T
        cond = np.linalg.cond(a_t)
        if not np.isfinite(cond) or cond > 1e12:
            raise TrajectoryError(f"the structure matrix is singular (condition number"
                                  f" {cond:.3g}); actuated joint angles cannot be converted",
                                  file=file, key="space")
    elif space == "joints":
        coords, what = joint_names, "joint"
    else:
        raise TrajectoryError(f"unknown trajectory space '{space}'; use 'joints' or"
                              " 'actuators'", file=file, key="space")
    valid = check_names(coords, what, file)
    required = ["t", *coords]
    kind = trajectory_format(path, fmt)
    units: dict[str, str] = {}
    source = (_parquet_tables if kind == "parquet" else _csv_tables)(
        path, file, valid, required, space, joint_names, actuator_names, max(chunk_rows, HALO),
        units)
    scale = 1.0       # each angle column is converted by apply_column_units
    check = None

    def to_theta(x):
        return x if a_t is None else np.linalg.solve(a_t, x.T).T

    t_prev = None
    pending = None        # the chunk waiting for its right-hand halo
    tail = None           # (t, pos, vel) of the last HALO rows before ``pending``
    for names, first, table in source:
        _check_table(table, names, first, file, t_prev, kind == "parquet")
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
        import dataclasses
        yield dataclasses.replace(out, warnings=check.warnings(file))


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
                      source=file)
