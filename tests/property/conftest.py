"""Hypothesis settings of the property suite, and its summary line.

Profiles (follow ``HYPOTHESIS_PROFILE``, see tests/conftest.py: ``ci`` -> ``grm-ci``,
``thorough`` -> ``grm-thorough``; ``GRM_PROPERTY_PROFILE`` picks one directly):

* ``grm-ci``: the per-test example counts below (~260 examples in all), derandomized (the
  same examples on every run), no deadline (a case loads, compiles and runs several
  analyses).
* ``grm-thorough``: ten times as many, at random, for a local hunt; failing examples are
  saved in ``<repo>/.hypothesis/examples`` (git-ignored) and replayed first on the next
  run on that machine.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

from .strategies import MARGINS, STATS

REPO = Path(__file__).resolve().parents[2]
DATABASE = DirectoryBasedExampleDatabase(str(REPO / ".hypothesis" / "examples"))

_common = dict(deadline=None, database=DATABASE, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                      HealthCheck.data_too_large])
settings.register_profile("grm-ci", max_examples=40, derandomize=True,
                          **dict(_common, database=None))
settings.register_profile("grm-thorough", max_examples=400, **_common)
PROFILE_NAME = os.environ.get("GRM_PROPERTY_PROFILE") or {
    "thorough": "grm-thorough"}.get(os.environ.get("HYPOTHESIS_PROFILE", "ci"), "grm-ci")
SCALE = {"grm-ci": 1, "grm-thorough": 10}[PROFILE_NAME]   # each test's count is multiplied


def budget(examples: int) -> settings:
    """The profile's settings with ``examples`` (times the profile's scale) examples."""
    return settings(settings.get_profile(PROFILE_NAME), max_examples=examples * SCALE)

_START = time.perf_counter()


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not STATS:
        return
    tr = terminalreporter
    tr.section("random mechanisms (tests/property)")
    per_test = {k.split(":", 1)[1]: v for k, v in STATS.items() if k.startswith("examples:")}
    total = sum(per_test.values())
    tr.write_line(f"profile {PROFILE_NAME}: {total} examples run in"
                  f" {time.perf_counter() - _START:.1f} s")
    for name, v in sorted(per_test.items()):
        tr.write_line(f"  {name}: {v}")
    verdicts = {k: v for k, v in STATS.items() if k.startswith("load:")}
    tr.write_line("  grmtool verdicts: " + ", ".join(f"{k[5:]} {v}" for k, v in sorted(verdicts.items())))
    feats = {k[5:]: v for k, v in STATS.items() if k.startswith("feat:")}
    tr.write_line("  features (over all examples): " +
                  ", ".join(f"{k} {v}" for k, v in sorted(feats.items())))
    if MARGINS:
        tr.write_line("  worst error / tolerance: " +
                      ", ".join(f"{k} {v:.2g}" for k, v in sorted(MARGINS.items())))
