"""Sizing from the load histories (``grmtool report``): gears, bearings, motors.

- :func:`build_report` (report.py): Results + the Mechanism's compiled sizing part
  (``Mechanism.sizing``, :mod:`grmtool.model.sizing_part`) -> data; :mod:`config`: its
  settings with their sources, and the checks that need the geometry; :mod:`verdict`: the
  status; :mod:`report_text`: the tables and detail rows;
- :mod:`loads`: peak, RMS, cycle counting, fatigue-equivalent loads, swings;
- :mod:`gears` (formulas in :mod:`gear_factors`), :mod:`bearings`, :mod:`motors`: the
  ratings, plain functions -> dicts;
- :mod:`materials`: gear material presets with their sources;
- :func:`write_report` (write.py): report.json, report.md, plots; :func:`run_report`
  (run.py): the whole command as one call.
"""
from .report import Report, build_report
from .report_text import tables
from .run import run_report
from .write import write_report

__all__ = ["Report", "build_report", "tables", "write_report", "run_report"]
