"""The text of a trajectory CSV file, read in chunks of rows: encodings (UTF-8 with or
without a BOM, UTF-16 with a BOM), line endings, blank lines, the header line, and the
numbers of each chunk parsed by :func:`numpy.loadtxt` in blocks (a block that fails is
re-scanned row by row to name the bad line and cell)."""
from __future__ import annotations

import csv
from collections.abc import Iterator

import numpy as np

from grmtool.errors import TrajectoryError
from grmtool.trajectory.columns import looks_numeric, parse_header

BLOCK = 65536
#: Longest line of a CSV trajectory: a row of 3n + 7 numbers is a few hundred characters;
#: a far longer line is not a trajectory row (and parsing it would take seconds and GBs).
MAX_LINE_CHARS = 100_000


def is_blank(line: str) -> bool:
    return not line.strip(" \t,")


def bad_cell(cell: str) -> str | None:
    """Why ``cell`` is not a number loadtxt would read, or None if it is one."""
    s = cell.strip()
    if not s:
        return "empty cell; every cell needs a number"
    try:
        if not s.isascii() or "_" in s:
            raise ValueError
        float(s)
    except ValueError:
        if "," in s and looks_numeric(s.replace(",", ".", 1)):
            return f"'{s}' is not a number (use '.' as the decimal separator)"
        return f"'{s}' is not a number"
    return None


def locate_bad_row(block: list[str], first_line: int, names: list[str], file: str) -> None:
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
            why = bad_cell(cell)
            if why is not None:
                raise TrajectoryError(why, file=file, key=names[j], line=lineno)


def parse_numbers(data: list[str], first_line: int, names: list[str], file: str) -> np.ndarray:
    """Parse the data rows (line ``first_line`` onwards) into an (M, k) float64 array."""
    k = len(names)
    m = len(data)
    out = np.empty((m, k), dtype=np.float64)
    for start in range(0, m, BLOCK):
        block = data[start:start + BLOCK]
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
            locate_bad_row(block, first_line + start, names, file)
            raise TrajectoryError(f"cannot parse lines {first_line + start} to "
                                  f"{first_line + start + len(block) - 1}: {reason}",
                                  file=file, line=first_line + start)
        out[start:start + len(block)] = values
    return out


def csv_tables(path, file: str, valid, required, space, joint_names, actuator_names,
               chunk_rows: int | None, units: dict | None = None
               ) -> Iterator[tuple[list[str], int, np.ndarray]]:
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
            raise not_utf8(path, file, exc) from None
        if header is None:
            raise TrajectoryError(f"the file is empty; it needs a header ({','.join(required)})"
                                  " and at least one row", file=file, line=1)
        if len(header) > MAX_LINE_CHARS:
            raise long_line(len(header), file, lineno)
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
                    raise long_line(len(line), file, lineno)
                if is_blank(line):
                    if blank_at is None:
                        blank_at = lineno
                    continue
                if blank_at is not None:
                    raise TrajectoryError("blank line between data rows; delete it", file=file,
                                          line=blank_at)
                block.append(line)
                if chunk_rows is not None and len(block) >= chunk_rows:
                    yield names, first, parse_numbers(block, first, names, file)
                    any_rows = True
                    first = lineno + 1
                    block = []
        except UnicodeDecodeError as exc:
            raise not_utf8(path, file, exc) from None
        if block:
            yield names, first, parse_numbers(block, first, names, file)
            any_rows = True
        if not any_rows:
            raise TrajectoryError("the file has a header but no data rows", file=file,
                                  line=(blank_at or lineno + 1))


def not_utf8(path, file: str, exc: UnicodeDecodeError) -> TrajectoryError:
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


def long_line(length: int, file: str, lineno: int) -> TrajectoryError:
    return TrajectoryError(f"the line is {length} characters long, more than the"
                           f" {MAX_LINE_CHARS} of any trajectory row; is this a CSV file"
                           " with one row per line?", file=file, line=lineno)
