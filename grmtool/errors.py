"""Plain exception types carrying where a problem is (file, key path, line).

The CLI maps every :class:`GrmError` to one line on stderr and exit code 2. This module
stays at the root of the package, in no layer's folder: every layer raises these types,
and it imports nothing of grmtool.
"""
from __future__ import annotations


class GrmError(Exception):
    """A user-facing error: bad input, or a mechanism that is not a proper GRM.

    Parameters
    ----------
    message : what is wrong and what would be valid.
    file : the input file, if known.
    key : dotted key path in a mechanism file (``gears.g52.contact``) or a CSV column.
    line : 1-based line (YAML) or row (CSV) number, if known.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 line: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.line = line

    def located(self, *, file: str | None = None, key: str | None = None,
                line: int | None = None) -> "GrmError":
        """Return a copy with missing location fields filled in."""
        err = type(self)(self.message, file=self.file or file, key=self.key or key,
                         line=self.line or line)
        return err

    def __str__(self) -> str:
        where = ""
        if self.file:
            where = self.file
            if self.line:
                where += f":{self.line}"
            where += ": "
        elif self.line:
            where = f"line {self.line}: "
        key = f"{self.key}: " if self.key else ""
        return f"{where}{key}{self.message}"


class MechanismError(GrmError):
    """The mechanism file is malformed or describes no proper geared robotic mechanism."""


class TrajectoryError(GrmError):
    """The trajectory file or arrays are malformed."""


class OutputError(GrmError):
    """An output folder cannot be written safely."""


class SweepError(GrmError):
    """The sweep file, its parameters or the sweep's output folder are unusable."""
