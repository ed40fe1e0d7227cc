"""Angles of a trajectory are never guessed silently (issue 11, item 3): a column may
declare its unit (``waist[deg]``); a file read in radians whose angles look like degrees
gets a warning on stderr and in summary.json naming the column and ``--angle-unit deg``,
through the CSV reader, the Parquet reader and the streaming reader."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import PAPER, error_line, ok
from grmtool import load_mechanism
from grmtool.trajectory import read_trajectory_csv
from grmtool.trajectory.stream import iter_trajectory

JOINTS = ["waist", "shoulder", "elbow"]
END_DEG = (90.0, 45.0, -30.0)     # a 1.8 s quintic move, written in degrees


def _move(duration=1.8, end=END_DEG, rows=181):
    t = np.linspace(0.0, duration, rows)
    s = t / duration
    b = 10 * s**3 - 15 * s**4 + 6 * s**5
    return t, np.outer(b, end)


def _write(folder: Path, header=("t", *JOINTS), duration=1.8, end=END_DEG, name="traj.csv"):
    t, q = _move(duration, end)
    lines = [",".join(header)] + [",".join(f"{x:.17g}" for x in (ti, *qi)) for ti, qi in zip(t, q)]
    path = folder / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _warning(path, evidence: str) -> str:
    return (f"{path}: columns 'waist', 'shoulder', 'elbow' read in radians look like degrees"
            f" ({evidence}): no robot joint goes beyond ±4π (two turns) or turns faster than"
            " 50 rad/s; if the angles are in degrees, give --angle-unit deg (or declare the"
            " unit in the header, e.g. waist[deg])")


EVIDENCE = ("waist: |angle| up to 90 rad, speed up to 93.75 rad/s; shoulder: |angle| up to 45"
            " rad; elbow: |angle| up to 30 rad")


def test_degrees_read_as_radians_warn_on_stderr_and_in_summary(tmp_path):
    traj = _write(tmp_path)
    r = ok("analyze", PAPER, traj, "--out", tmp_path / "out", "--no-plots")
    assert r.stderr.strip() == "warning: " + _warning(traj, EVIDENCE)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert _warning(traj, EVIDENCE) in summary["warnings"]


def test_speed_alone_gives_the_warning(tmp_path):
    # 10 degrees in 0.1 s: every angle within ±4π, but 187 "rad/s" at the waist
    traj = _write(tmp_path, duration=0.1, end=(10.0, 5.0, 2.0))
    tr = read_trajectory_csv(traj, JOINTS)
    assert tr.warnings == (
        f"{traj}: columns 'waist', 'shoulder' read in radians look like degrees (waist: speed"
        " up to 187.5 rad/s; shoulder: speed up to 93.75 rad/s): no robot joint goes beyond"
        " ±4π (two turns) or turns faster than 50 rad/s; if the angles are in degrees, give"
        " --angle-unit deg (or declare the unit in the header, e.g. waist[deg])",)


def test_no_warning_when_the_unit_is_given(tmp_path):
    traj = _write(tmp_path)
    r = ok("analyze", PAPER, traj, "--out", tmp_path / "deg", "--no-plots", "--angle-unit", "deg")
    assert r.stderr == ""
    assert json.loads((tmp_path / "deg" / "summary.json").read_text())["warnings"] == []
    declared = _write(tmp_path, header=("t[s]", "waist[deg]", "shoulder[deg]", "elbow [ deg ]"),
                      name="declared.csv")
    r = ok("analyze", PAPER, declared, "--out", tmp_path / "declared", "--no-plots")
    assert r.stderr == ""
    a = json.loads((tmp_path / "deg" / "summary.json").read_text())["actuators"]
    b = json.loads((tmp_path / "declared" / "summary.json").read_text())["actuators"]
    assert a == b


def test_header_units_convert_each_column(tmp_path):
    t, q = _move()
    qd = np.gradient(q, t, axis=0)
    header = "t,waist[deg],waist_d[deg/s],shoulder[rad],elbow[deg],elbow_dd[rad/s^2]"
    rows = [header] + [f"{a:.17g},{b[0]:.17g},{c[0]:.17g},{np.deg2rad(b[1]):.17g},{b[2]:.17g},0"
                       for a, b, c in zip(t, q, qd)]
    path = tmp_path / "mixed.csv"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    for angle_unit in ("rad", "deg"):       # a declared unit wins over --angle-unit
        tr = read_trajectory_csv(path, JOINTS, angle_unit=angle_unit)
        np.testing.assert_allclose(tr.theta[:, 0], np.deg2rad(q[:, 0]), rtol=1e-15)
        np.testing.assert_allclose(tr.theta_d[:, 0], np.deg2rad(qd[:, 0]), rtol=1e-15)
        np.testing.assert_allclose(tr.theta[:, 1], np.deg2rad(q[:, 1]), rtol=1e-15)
        np.testing.assert_allclose(tr.theta[:, 2], np.deg2rad(q[:, 2]), rtol=1e-15)
        assert tr.warnings == ()


def test_streaming_reader_warns_in_the_last_chunk(tmp_path):
    traj = _write(tmp_path)
    chunks = list(iter_trajectory(traj, JOINTS, chunk_rows=64))
    assert len(chunks) == 3
    assert [c.warnings for c in chunks[:-1]] == [(), ()]
    assert chunks[-1].warnings == (_warning(traj, EVIDENCE),)


def test_parquet_reader_warns(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq
    t, q = _move()
    path = tmp_path / "traj.parquet"
    pq.write_table(pa.table({"t": t, "waist": q[:, 0], "shoulder": q[:, 1], "elbow": q[:, 2]}), path)
    chunks = list(iter_trajectory(path, JOINTS))
    assert chunks[-1].warnings == (_warning(path, EVIDENCE),)
    named = tmp_path / "declared.parquet"
    pq.write_table(pa.table({"t": t, "waist[deg]": q[:, 0], "shoulder[deg]": q[:, 1],
                             "elbow[deg]": q[:, 2]}), named)
    chunks = list(iter_trajectory(named, JOINTS))
    assert chunks[-1].warnings == ()
    np.testing.assert_allclose(chunks[-1].theta[-1], np.deg2rad(END_DEG), rtol=1e-15)


def test_actuator_space_warns_on_the_joint_angles(tmp_path):
    mech = load_mechanism(PAPER)
    t, q = _move()
    Q = q @ mech.A            # actuated joint angles (degrees-sized numbers), Q = A^T Theta
    names = list(mech.actuator_names)
    rows = [",".join(["t", *names])] + [",".join(f"{x:.17g}" for x in (a, *b)) for a, b in zip(t, Q)]
    path = tmp_path / "act.csv"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    tr = read_trajectory_csv(path, JOINTS, space="actuators", actuator_names=names,
                             structure_matrix=mech.A)
    assert len(tr.warnings) == 1
    assert tr.warnings[0].startswith(f"{path}: the actuator columns (joint waist, shoulder,"
                                     " elbow) read in radians look like degrees")


def test_report_warns_too(tmp_path):
    sized = PAPER.parent / "paper-3dof-sized.yaml"
    traj = _write(tmp_path)
    from cli_helpers import run
    r = run("report", sized, traj, "--out", tmp_path / "rep", "--no-plots")
    assert r.exit_code in (0, 1, 3), r.stdout + r.stderr
    assert "warning: " + _warning(traj, EVIDENCE) in r.stderr
    summary = json.loads((tmp_path / "rep" / "summary.json").read_text())
    assert _warning(traj, EVIDENCE) in summary["warnings"]


@pytest.mark.parametrize("header, message", [
    ("t,waist[mm],shoulder,elbow",
     ":1: waist[mm]: the unit [mm] of column 'waist[mm]' is not an angle unit; this column"
     " takes [deg] or [rad]"),
    ("t[ms],waist,shoulder,elbow",
     ":1: t[ms]: the unit [ms] of column 't[ms]' is not one grmtool reads: 't' is in s (write"
     " 't[s]' or 't')"),
])
def test_wrong_header_unit_is_refused(tmp_path, header, message):
    traj = _write(tmp_path, header=header.split(","))
    from cli_helpers import run
    line = error_line(run("analyze", PAPER, traj, "--out", tmp_path / "out"))
    assert line == f"error: {traj}{message}"
    assert not (tmp_path / "out").exists()
