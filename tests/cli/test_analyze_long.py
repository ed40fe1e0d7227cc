"""`grmtool analyze` for long runs: --tables, --every, --precision single, --summary-only,
--no-spectra, --threads; the summary and spectra always see every sample."""
from __future__ import annotations

import json

import numpy as np
import pytest

from cli_helpers import PAPER, error_line, listing, ok, run

SPECTRA = ["rainflow.csv", "spectrum_bearings.csv", "spectrum_gears.csv"]


@pytest.fixture(scope="module")
def cycle(tmp_path_factory):
    d = tmp_path_factory.mktemp("cycle")
    traj = d / "cycle.csv"
    ok("trajectory", PAPER, "--out", traj, "--via", "60,20,-30", "--dwell", "0.05", "--return",
       "--duration", "0.3", "--rate", "1000")
    full = d / "full"
    ok("analyze", PAPER, traj, "--out", full, "--no-plots")
    return traj, full


def _summary(folder):
    return json.loads((folder / "summary.json").read_text())


def _same_summary(a, b):
    for group in ("actuators", "gears", "bearings"):
        assert a[group] == b[group]
    assert a["spectra"] == b["spectra"]


def test_summary_only(tmp_path, cycle):
    traj, full = cycle
    out = tmp_path / "s"
    ok("analyze", PAPER, traj, "--out", out, "--no-plots", "--summary-only")
    assert listing(out) == sorted(SPECTRA + ["summary.json"])
    s = _summary(out)
    assert s["tables"] == {"written": [], "every": 1, "precision": "double", "complete": False}
    _same_summary(s, _summary(full))
    for f in SPECTRA:
        assert (out / f).read_bytes() == (full / f).read_bytes()
    # sizing refuses a folder without every table
    line = error_line(run("report", PAPER, "--results", out, "--no-plots"))
    assert "--summary-only" in line


def test_every_precision_tables(tmp_path, cycle):
    traj, full = cycle
    out = tmp_path / "e"
    ok("analyze", PAPER, traj, "--out", out, "--no-plots", "--every", "7", "--precision", "single",
       "--tables", "gears,actuators")
    assert listing(out) == sorted(["actuators.csv", "gears.csv", "summary.json"] + SPECTRA)
    a = np.loadtxt(full / "gears.csv", delimiter=",", skiprows=1)
    b = np.loadtxt(out / "gears.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(b[:, 0], a[::7, 0])
    # float32 values of the same numbers (the full table holds 10 digits)
    np.testing.assert_allclose(b[:, 1:], a[::7, 1:], rtol=1e-6, atol=1e-9)
    # 9 digits of float32 values: each within 1e-8 of its float32 (a float64 written with
    # 10 digits may be 6e-8 away)
    np.testing.assert_allclose(b[:, 1:].astype(np.float32).astype(float), b[:, 1:], rtol=1e-8,
                               atol=0)
    _same_summary(_summary(out), _summary(full))
    assert _summary(out)["tables"]["every"] == 7


def test_parquet_single(tmp_path, cycle):
    pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq
    traj, _ = cycle
    out = tmp_path / "p"
    ok("analyze", PAPER, traj, "--out", out, "--no-plots", "--format", "parquet",
       "--precision", "single", "--no-spectra", "--threads", "2")
    schema = pq.read_schema(out / "gears.parquet")
    assert str(schema.field("t").type) == "double"
    assert str(schema.field("g41.tangential").type) == "float"
    assert not [f for f in listing(out) if f in SPECTRA]


@pytest.mark.parametrize("args, key", [
    (["--tables", "gears,motors"], "--tables"),
    (["--every", "0"], "--every"),
    (["--precision", "half"], "--precision"),
    (["--threads", "0"], "--threads"),
])
def test_bad_long_run_options(tmp_path, cycle, args, key):
    traj, _ = cycle
    line = error_line(run("analyze", PAPER, traj, "--out", tmp_path / "x", *args))
    assert key in line
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_summary_only_long_chunks_compiled_peaks(tmp_path, monkeypatch):
    """Chunks long enough for the compiled peaks pass (rows of the generated kernel's
    output, bearing magnitudes never built): the summary and spectra are those of the
    full run's numpy peaks over the written tables, to the bit."""
    from grmtool.output import streamstats
    traj = tmp_path / "long.csv"
    ok("trajectory", PAPER, "--out", traj, "--via", "60,20,-30", "--return",
       "--duration", "0.3", "--rate", "1000", "--repeat", "100")
    full, short = tmp_path / "full", tmp_path / "short"
    ok("analyze", PAPER, traj, "--out", full, "--no-plots", "--tables", "actuators,gears,bearings",
       "--engine", "generated")
    calls = []
    real = streamstats._fused_kernel
    monkeypatch.setattr(streamstats, "_fused_kernel", lambda: calls.append(1) or real())
    ok("analyze", PAPER, traj, "--out", short, "--no-plots", "--summary-only",
       "--engine", "generated")
    assert calls, "the compiled peaks pass was not taken"
    a, b = _summary(short), _summary(full)
    assert a["samples"] == b["samples"] > streamstats.FUSED_MIN_SAMPLES
    _same_summary(a, b)
    for name in SPECTRA:
        assert (short / name).read_bytes() == (full / name).read_bytes()
