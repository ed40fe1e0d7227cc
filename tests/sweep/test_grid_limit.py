"""An oversized sweep (a typo such as ``num: 100000`` on two parameters: 1e10 variants)
is refused at once, with its count and the limit, in bounded memory; --max-variants
raises the limit."""
from __future__ import annotations

import resource
import time

from grmtool.sweep.plan import plan_sweep

from sweep_helpers import SWEEP, error_line, run, write_sweep

HUGE = SWEEP.replace("range: {start: 12, stop: 40, num: 8}", "range: {start: 12, stop: 40, num: 100000}") \
            .replace("values: [1.0, 2.0, 3.0]", "range: {start: 1.0, stop: 3.0, num: 100000}")


def test_an_oversized_grid_is_refused_at_once(tmp_path):
    path = write_sweep(tmp_path, HUGE)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tic = time.perf_counter()
    r = run("sweep", path, "--out", tmp_path / "out", "--workers", "0", "--engine", "numpy")
    assert time.perf_counter() - tic < 30
    assert r.exit_code == 2
    line = error_line(r)
    assert "the sweep has 20,000,000,000 variants, more than the limit of 100,000" in line
    assert "--max-variants" in line and "samples" in line and str(path) in line
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 200_000   # KB
    assert not (tmp_path / "out").exists()


def test_max_variants_raises_or_lowers_the_limit(tmp_path):
    path = write_sweep(tmp_path)
    assert plan_sweep(path, max_variants=48).n == 48
    r = run("sweep", path, "--out", tmp_path / "out", "--workers", "0", "--engine", "numpy",
            "--max-variants", "47")
    assert r.exit_code == 2
    assert "the sweep has 48 variants, more than the limit of 47" in error_line(r)
