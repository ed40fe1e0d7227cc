"""Suite-wide settings: a temporary kernel cache for the whole session, and the hypothesis
profiles.

* Every test (and every subprocess it starts: they inherit the environment) compiles and
  loads kernels in one temporary folder made for this session, never in the user's
  ``~/.cache``; it is deleted at the end. The suite runs on two pytest-xdist workers
  (``-n 2`` in pyproject.toml); they share that folder (the kernel cache is safe for
  concurrent compiles). ``GRMTOOL_TEST_CACHE_DIR=DIR`` keeps it in DIR
  instead, across sessions (a developer's faster reruns; CI does not set it).
* BLAS runs on one thread (``OPENBLAS_NUM_THREADS=1``, unless set): the two workers
  already use both cores, and OpenBLAS's threads spin while they wait, which multiplied
  the CPU time of the simultaneous method's small solves (a property test took 238 s of
  CPU instead of ~5 s next to the other worker's kernel compiles).
* Hypothesis profiles (``HYPOTHESIS_PROFILE``): ``ci`` (default) is derandomized, so
  that a run tests the same examples every time; ``thorough`` searches at random, with
  the property suite's ten-fold example counts (see tests/property/conftest.py).
* Markers: ``property`` (tests/property, random mechanisms), ``slow`` (a test that
  compiles kernels or starts processes) and ``exhaustive`` (a compiled-kernel check
  repeated on more mechanisms or random draws than the default run, see
  tests/kernel_sets.py; pyproject.toml's ``-m "not exhaustive"`` leaves them out, and
  ``python -m pytest -m exhaustive`` runs them); the fast developer command is
  ``python -m pytest -m "not slow and not property"``.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

_KEEP = os.environ.get("GRMTOOL_TEST_CACHE_DIR")
# pytest-xdist: the workers (processes started after this file is read, inheriting the
# environment) share the controller's session cache, so a kernel compiles once per run
_WORKER = "PYTEST_XDIST_WORKER" in os.environ
_SHARED = os.environ.get("GRMTOOL_TEST_SESSION_CACHE") if _WORKER else None
if _KEEP:
    KERNEL_CACHE = Path(_KEEP)
elif _SHARED:
    KERNEL_CACHE = Path(_SHARED)
else:
    KERNEL_CACHE = Path(tempfile.mkdtemp(prefix="grmtool-test-kernels-"))
    os.environ["GRMTOOL_TEST_SESSION_CACHE"] = str(KERNEL_CACHE)
os.environ["GRMTOOL_CACHE_DIR"] = str(KERNEL_CACHE)
for _blas in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_blas, "1")
os.environ.setdefault("HYPOTHESIS_PROFILE", "ci")

from hypothesis import settings  # noqa: E402

settings.register_profile("ci", derandomize=True, deadline=None, print_blob=True,
                          database=None)
settings.register_profile("thorough", derandomize=False, deadline=None, print_blob=True)
settings.load_profile(os.environ["HYPOTHESIS_PROFILE"])

_HERE = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    import pytest
    for item in items:
        try:
            rel = Path(str(item.fspath)).resolve().relative_to(_HERE)
        except ValueError:
            continue
        if rel.parts and rel.parts[0] == "property":
            item.add_marker(pytest.mark.property)


def pytest_sessionfinish(session, exitstatus):
    if not _KEEP and not _WORKER:            # the controller removes the shared cache
        shutil.rmtree(KERNEL_CACHE, ignore_errors=True)
