"""The streamed analysis: chunking changes no number, Parquet tables hold what the CSV
tables hold, and --profile reports every stage."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import grmtool
from grmtool.analysis import analyze_file
from cli_helpers import PAPER, ok

STAGES = {"load", "compile/cache load", "kinematics", "step 1", "step 2", "write"}


def _positions_only(src: Path, dst: Path, rows: int = 700) -> Path:
    with open(src, newline="") as f:
        table = list(csv.reader(f))[: rows + 1]
    keep = [i for i, n in enumerate(table[0]) if not n.endswith(("_d", "_dd"))]
    dst.write_text("\n".join(",".join(r[i] for i in keep) for r in table) + "\n")
    return dst


def _csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_chunking_changes_nothing(tmp_path):
    """Rates splined on overlapping windows and results appended chunk by chunk equal one
    chunk of the whole file (tables and summary peaks)."""
    mech = grmtool.load_mechanism(PAPER)
    traj = _positions_only(PAPER.parent / "paper-3dof-reach.csv", tmp_path / "pos.csv")
    one = analyze_file(mech, traj, tmp_path / "one", plots=False)
    many = analyze_file(mech, traj, tmp_path / "many", plots=False, chunk_rows=150)
    assert one["rates_derived"] and one["samples"] == many["samples"] == 700
    for name in ("actuators", "gears", "bearings", "checks", "joints"):
        h1, a = _csv(tmp_path / "one" / f"{name}.csv")
        h2, b = _csv(tmp_path / "many" / f"{name}.csv")
        assert h1 == h2
        scale = np.maximum(np.abs(a).max(axis=0), 1e-9)
        assert (np.abs(a - b) / scale).max() < 1e-9, name
    for group in ("actuators", "gears", "bearings"):
        for col, v in one[group].items():
            assert np.isclose(many[group][col]["peak"], v["peak"], rtol=1e-9, atol=1e-12)
            assert np.isclose(many[group][col]["rms"], v["rms"], rtol=1e-9, atol=1e-12)


def test_parquet_tables_hold_the_csv_numbers(tmp_path, paper_traj):
    ok("analyze", PAPER, paper_traj, "--out", tmp_path / "c", "--no-plots")
    ok("analyze", PAPER, paper_traj, "--out", tmp_path / "p", "--no-plots", "--format", "parquet")
    for name in ("actuators", "gears", "bearings", "checks", "joints"):
        header, a = _csv(tmp_path / "c" / f"{name}.csv")
        table = pq.read_table(tmp_path / "p" / f"{name}.parquet")
        assert table.column_names == header
        b = np.column_stack([table.column(k).to_numpy() for k in header])
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max()), name
    assert json.loads((tmp_path / "p" / "summary.json").read_text())["format"] == "parquet"


# (a profile compiles the kernel's two stopped variants: the generated kernel's are
# enough, the topology kernel is the same source in its other mode)
@pytest.mark.parametrize("engine", ["numpy", pytest.param("generated", marks=pytest.mark.slow)])
def test_profile_reports_every_stage(tmp_path, paper_traj, engine):
    r = ok("analyze", PAPER, paper_traj, "--out", tmp_path / "o", "--no-plots", "--profile",
           "--engine", engine)
    for stage in STAGES:
        assert stage in r.stdout
    prof = json.loads((tmp_path / "o" / "summary.json").read_text())["profile"]
    assert set(prof) == STAGES and all(v >= 0 for v in prof.values())
    assert (prof["compile/cache load"] > 0) == (engine != "numpy")
