"""Which tables an analysis folder holds (:class:`TableOptions`: ``--tables``, ``--every``,
``--precision``, ``--summary-only``) and the table builders by name (:data:`TABLES`)."""
from __future__ import annotations

from ..errors import OutputError
from .tables import actuator_columns, bearing_columns, check_columns, gear_columns, joint_columns

TABLES = {
    "actuators": actuator_columns,
    "gears": gear_columns,
    "bearings": bearing_columns,
    "checks": check_columns,
    "joints": joint_columns,
}

class TableOptions:
    """Which tables an :class:`AnalysisSink` writes, how thinned and how precise."""

    def __init__(self, tables=None, every: int = 1, precision: str = "double",
                 summary_only: bool = False):
        if tables is not None:
            tables = [t.strip() for t in tables if t.strip()]
            bad = [t for t in tables if t not in TABLES]
            if bad or not tables:
                raise OutputError(f"unknown table '{bad[0] if bad else ''}'; choose from "
                                  f"{', '.join(TABLES)} (comma separated)", key="--tables")
        if isinstance(every, bool) or int(every) != every or every < 1:
            raise OutputError(f"--every takes a whole number >= 1, got {every!r}", key="--every")
        if precision not in ("double", "single"):
            raise OutputError(f"unknown precision '{precision}'; use double or single",
                              key="--precision")
        self.tables = list(TABLES) if tables is None else tables
        if summary_only:
            self.tables = []
        self.every = int(every)
        self.precision = precision
        self.summary_only = bool(summary_only)

    @property
    def complete(self) -> bool:
        """Every table, every sample, float64: readable back for ``report --results``."""
        return (self.tables == list(TABLES) and self.every == 1
                and self.precision == "double")

    def record(self) -> dict:
        return {"written": list(self.tables), "every": self.every,
                "precision": self.precision, "complete": self.complete}
