"""`grmtool analyze`: output folder, columns, methods, safety of the output folder, and
one-line errors for bad trajectory files."""
from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import (MECH_IDS, MECHANISMS, PAPER, error_line, graph_json,
                         listing, ok, run, short_trajectory)

CSVS = ["actuators.csv", "gears.csv", "bearings.csv", "checks.csv", "joints.csv"]
SPECTRA = ["spectrum_gears.csv", "spectrum_bearings.csv", "rainflow.csv"]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def expected_columns(data: dict) -> dict[str, list[str]]:
    """The documented columns (model.md section 9) of each CSV, from `graph --json`."""
    return {
        "actuators.csv": ["t"] + [f"{a}.{q}" for a in data["actuators"]
                                  for q in ("torque", "speed", "power")],
        "gears.csv": ["t"] + [f"{g}.{q}" for g in data["gear_pairs"]
                              for q in ("tangential", "radial", "axial")],
        "bearings.csv": ["t"] + [f"{j}.{q}" for j in data["joints"]
                                 for q in ("fx", "fy", "fz", "mx", "my", "radial", "axial",
                                           "tilt")],
        "checks.csv": ["t", "kinetic_energy", "potential_energy", "power_residual",
                       "axial_residual"],
        "joints.csv": ["t"] + [f"{j}.{q}" for j in data["joints"] for q in ("angle", "rate")],
    }


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


def no_leftovers(parent: Path, out: Path):
    """Neither the output folder nor a temporary `.partial-` / `.old-` folder exists."""
    assert not out.exists()
    assert not [p for p in parent.iterdir() if ".partial-" in p.name or ".old-" in p.name]


@pytest.mark.slow
@pytest.mark.parametrize("mech", MECHANISMS, ids=MECH_IDS)
def test_analyze_every_mechanism(tmp_path, mech):
    traj = short_trajectory(mech, tmp_path)
    out = tmp_path / "out"
    r = ok("analyze", mech, traj, "--out", out)
    assert "Traceback" not in r.stdout + r.stderr
    files = listing(out)
    for name in CSVS + ["summary.json"]:
        assert name in files, name
    pngs = [f for f in files if f.endswith(".png")]
    assert len(pngs) >= 3, files   # motor torques, gear forces, bearing loads
    for f in pngs:
        assert (out / f).read_bytes()[:8] == PNG_SIGNATURE, f
    # nothing left beside the output folder
    assert listing(tmp_path) == sorted([traj.name, "out"])

    data = graph_json(mech)
    t_in = np.loadtxt(traj, delimiter=",", skiprows=1, ndmin=2)[:, 0]
    for name, columns in expected_columns(data).items():
        header, values = read_csv(out / name)
        assert header == columns, name
        assert values.shape == (t_in.shape[0], len(columns)), name
        assert np.all(np.isfinite(values)), name
        np.testing.assert_allclose(values[:, 0], t_in, rtol=1e-9, atol=0)

    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "two-step"
    assert summary["samples"] == t_in.shape[0]
    acts = expected_columns(data)["actuators.csv"][1:]
    assert set(summary["actuators"]) == set(acts)
    for v in summary["actuators"].values():
        assert {"peak", "at", "rms"} <= set(v)
    assert "timings" in summary and "residuals" in summary
    # power balance (model.md 10.2) holds in the written file too
    _, checks = read_csv(out / "checks.csv")
    _, motors = read_csv(out / "actuators.csv")
    peak_power = np.abs(motors[:, 3::3]).max()
    assert np.abs(checks[:, 3]).max() <= 1e-9 * max(peak_power, 1.0)


def test_analyze_no_plots(tmp_path, paper_traj):
    out = tmp_path / "out"
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    files = listing(out)
    assert not [f for f in files if f.endswith(".png")], files
    assert sorted(files) == sorted(CSVS + SPECTRA + ["summary.json"])


@pytest.mark.parametrize("method", ["two-step", "simultaneous"])
def test_analyze_verify(tmp_path, paper_traj, method):
    out = tmp_path / "out"
    r = ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots", "--verify",
           "--method", method)
    m = re.search(r"largest relative disagreement\s+([0-9.eE+-]+)", r.stdout)
    assert m, r.stdout
    assert float(m.group(1)) < 1e-9
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == method
    assert summary["verify"]["other_method"] != method
    worst = max(summary["verify"]["disagreement"].values())
    assert worst < 1e-9
    assert f"{worst:.3g}" == m.group(1)


def test_analyze_methods_agree(tmp_path, paper_traj):
    a, b = tmp_path / "a", tmp_path / "b"
    ok("analyze", PAPER, paper_traj, "--out", a, "--no-plots")
    ok("analyze", PAPER, paper_traj, "--out", b, "--no-plots", "--method", "simultaneous")
    assert json.loads((b / "summary.json").read_text())["method"] == "simultaneous"
    for name in ("actuators.csv", "gears.csv"):
        ha, va = read_csv(a / name)
        hb, vb = read_csv(b / name)
        assert ha == hb
        scale = np.abs(va[:, 1:]).max(axis=0, keepdims=True) + 1e-12
        # files hold 10 significant digits
        assert np.all(np.abs(va[:, 1:] - vb[:, 1:]) <= 1e-8 * scale + 1e-12), name


def test_analyze_rates_derived(tmp_path):
    """A positions-only file is accepted and the output says the rates were derived."""
    full = short_trajectory(PAPER, tmp_path)
    names = graph_json(PAPER)["primary_joints"]
    header = full.read_text().splitlines()[0].split(",")
    keep = [header.index(c) for c in ["t", *names]]
    table = np.loadtxt(full, delimiter=",", skiprows=1)[:, keep]
    pos = tmp_path / "positions.csv"
    np.savetxt(pos, table, delimiter=",", header=",".join(["t", *names]), comments="",
               fmt="%.17g")
    out = tmp_path / "out"
    r = ok("analyze", PAPER, pos, "--out", out, "--no-plots")
    assert "spline" in r.stdout
    assert json.loads((out / "summary.json").read_text())["rates_derived"]


# --------------------------------------------------------------------------- output folder

def test_existing_result_folder_refused_without_force(tmp_path, paper_traj):
    out = tmp_path / "out"
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    line = error_line(run("analyze", PAPER, paper_traj, "--out", out, "--no-plots"))
    assert "--force" in line and "out" in line
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert listing(tmp_path) == sorted([paper_traj.name, "out"])


def test_existing_result_folder_replaced_with_force(tmp_path, paper_traj):
    out = tmp_path / "out"
    ok("analyze", PAPER, paper_traj, "--out", out)            # with plots
    assert [f for f in listing(out) if f.endswith(".png")]
    (out / "summary.json").write_text(json.dumps(
        {**json.loads((out / "summary.json").read_text()), "stale": True}))
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots", "--force",
       "--method", "simultaneous")
    # replaced whole: the old plots are gone, the summary is the new one
    assert listing(out) == sorted(CSVS + SPECTRA + ["summary.json"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "simultaneous" and "stale" not in summary
    assert listing(tmp_path) == sorted([paper_traj.name, "out"])


@pytest.mark.parametrize("force", [False, True], ids=["plain", "force"])
def test_foreign_folder_never_replaced(tmp_path, paper_traj, force):
    out = tmp_path / "thesis"
    out.mkdir()
    (out / "chapter1.tex").write_text("precious")
    (out / "summary.json").write_text('{"not": "grmtool"}')
    (out / "sub").mkdir()
    (out / "sub" / "data.bin").write_bytes(b"\x00\x01")
    args = ["analyze", PAPER, paper_traj, "--out", out, "--no-plots"]
    line = error_line(run(*args, *(["--force"] if force else [])))
    assert "thesis" in line and "not a grmtool result folder" in line
    assert (out / "chapter1.tex").read_text() == "precious"
    assert (out / "summary.json").read_text() == '{"not": "grmtool"}'
    assert (out / "sub" / "data.bin").read_bytes() == b"\x00\x01"
    assert listing(out) == ["chapter1.tex", "sub", "summary.json"]
    assert listing(tmp_path) == sorted([paper_traj.name, "thesis"])


def test_out_is_a_file(tmp_path, paper_traj):
    out = tmp_path / "out"
    out.write_text("a file")
    line = error_line(run("analyze", PAPER, paper_traj, "--out", out, "--no-plots", "--force"))
    assert line.count(str(out)) == 1 and "not a folder" in line
    assert out.read_text() == "a file"


def test_existing_folder_refused_before_the_run(tmp_path):
    """The output folder is checked before the trajectory is read and analysed (a long run
    must not be lost to an --out mistake found at the end)."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,waist\n0,0\n")
    line = error_line(run("analyze", PAPER, bad, "--out", out))
    assert "not a grmtool result folder" in line and "bad.csv" not in line


def test_out_path_printed_literally(tmp_path, paper_traj):
    out = tmp_path / "run[s]"
    r = ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    assert "".join(f"results written to {out}/".split()) in "".join(r.stdout.split())
    assert (out / "summary.json").exists()


def test_empty_existing_folder_is_used(tmp_path, paper_traj):
    out = tmp_path / "out"
    out.mkdir()
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    assert "summary.json" in listing(out)


def test_out_in_new_parent(tmp_path, paper_traj):
    out = tmp_path / "runs" / "a" / "out"
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    assert "summary.json" in listing(out)
    assert listing(out.parent) == ["out"]


# --------------------------------------------------------------------------- bad trajectories

HEADER = "t,waist,shoulder,elbow"
GOOD_ROWS = ["0,0,0,0", "0.1,0.01,0.02,0.03", "0.2,0.02,0.04,0.06", "0.3,0.03,0.06,0.09"]


def _rows(*changes):
    rows = list(GOOD_ROWS)
    for i, row in changes:
        rows[i] = row
    return rows


BAD_TRAJECTORIES = {
    # name: (lines, column, line number in the file; the header is line 1)
    "missing-joint-column": (["t,waist,shoulder", "0,0,0", "0.1,0,0", "0.2,0,0", "0.3,0,0"],
                             "elbow", 1),
    "non-increasing-t": ([HEADER, *_rows((2, "0.1,0.02,0.04,0.06"))], "t", 4),
    "decreasing-t": ([HEADER, *_rows((3, "0.15,0.03,0.06,0.09"))], "t", 5),
    "nan-cell": ([HEADER, *_rows((1, "0.1,0.01,nan,0.03"))], "shoulder", 3),
    "too-few-rows": ([HEADER, *GOOD_ROWS[:3]], "waist_d", 4),
    "unknown-column": (["t,waist,shouldr,elbow", *GOOD_ROWS], "shouldr", 1),
    "text-in-number": ([HEADER, *_rows((2, "0.2,0.02,abc,0.06"))], "shoulder", 4),
    "empty-cell": ([HEADER, *_rows((3, "0.3,0.03,,0.09"))], "shoulder", 5),
    "short-row": ([HEADER, *_rows((2, "0.2,0.02"))], "shoulder", 4),
}


@pytest.mark.parametrize("case", list(BAD_TRAJECTORIES))
def test_bad_trajectory(tmp_path, case):
    lines, column, lineno = BAD_TRAJECTORIES[case]
    traj = tmp_path / "traj.csv"
    traj.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    line = error_line(run("analyze", PAPER, traj, "--out", out))
    assert line.startswith(f"error: {traj}:{lineno}: "), line
    assert column in line, line
    no_leftovers(tmp_path, out)


def test_bad_trajectory_keeps_old_results(tmp_path, paper_traj):
    """A failed run with --force leaves the previous results as they were."""
    out = tmp_path / "out"
    ok("analyze", PAPER, paper_traj, "--out", out, "--no-plots")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([HEADER, *_rows((1, "0.1,0.01,nan,0.03"))]) + "\n")
    error_line(run("analyze", PAPER, bad, "--out", out, "--force"))
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name or ".old-" in p.name]


def test_missing_trajectory_file(tmp_path):
    out = tmp_path / "out"
    line = error_line(run("analyze", PAPER, tmp_path / "nope.csv", "--out", out))
    assert "nope.csv" in line
    no_leftovers(tmp_path, out)


def test_console_script_bad_input(tmp_path):
    """The installed `grmtool` script: exit code 2, one line on stderr, no traceback."""
    exe = Path(sys.executable).parent / "grmtool"
    if not exe.exists():
        exe = Path(shutil.which("grmtool") or "grmtool")
    traj = tmp_path / "traj.csv"
    traj.write_text("\n".join([HEADER, *_rows((2, "0.2,0.02,abc,0.06"))]) + "\n")
    out = tmp_path / "out"
    p = subprocess.run([str(exe), "analyze", str(PAPER), str(traj), "--out", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr + p.stdout
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert f"{traj}:4: shoulder:" in lines[0]
    assert p.stdout == ""
    no_leftovers(tmp_path, out)
