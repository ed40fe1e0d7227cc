"""`grmtool simulate`: --torques and --track through the CLI; the output folder is a
trajectory that `grmtool analyze` takes as it is."""
from __future__ import annotations

import csv
import json

import numpy as np
import yaml

import grmtool
from grmtool.trajectory import quintic, write_trajectory_csv

from cli_helpers import PAPER, ok, run


def _table(path):
    with open(path, encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def _reference(tmp_path, mech):
    ref = quintic(0.2, [0.0, 0.0, 0.0], [0.6, -0.4, 0.8], rate_hz=100.0)
    path = tmp_path / "ref.csv"
    write_trajectory_csv(ref, path, mech.primary_joint_names)
    return ref, path


def test_simulate_torques_then_analyze_returns_them(tmp_path):
    mech = grmtool.load_mechanism(PAPER)
    ref, _ = _reference(tmp_path, mech)
    xi = 1.1 * grmtool.analyze(mech, ref).motor_torque.array
    motors = tmp_path / "motors.csv"
    with open(motors, "w", encoding="utf-8") as fh:
        fh.write("t," + ",".join(reversed(mech.actuator_names)) + "\n")   # any column order
        for t, row in zip(ref.t, xi):
            fh.write(",".join(repr(float(x)) for x in [t, *row[::-1]]) + "\n")
    r = ok("simulate", PAPER, "--torques", motors, "--out", tmp_path / "sim")
    assert "20 samples" in r.stdout or "21 samples" in r.stdout
    assert "RK45, rtol 1e-08, atol 1e-09" in r.stdout
    out = tmp_path / "sim"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "simulate" and summary["mode"] == "torques"
    assert summary["method"] == "RK45" and summary["rtol"] == 1e-8
    header, table = _table(out / "motors.csv")
    assert header == ["t", *mech.actuator_names]
    np.testing.assert_array_equal(table[:, 1:], xi)
    ok("analyze", PAPER, out / "trajectory.csv", "--out", tmp_path / "an", "--no-plots")
    header, act = _table(tmp_path / "an" / "actuators.csv")
    got = np.column_stack([act[:, header.index(f"{a}.torque")] for a in mech.actuator_names])
    assert np.abs(got - xi).max() <= 1e-8 * np.abs(xi).max()


def test_simulate_track_reports_saturation(tmp_path):
    raw = yaml.safe_load(PAPER.read_text())
    for name in raw["actuators"]:
        raw["actuators"][name]["peak_torque"] = 0.5
    limited = tmp_path / "limited.yaml"
    limited.write_text(yaml.safe_dump(raw), encoding="utf-8")
    mech = grmtool.load_mechanism(limited)
    _, ref_path = _reference(tmp_path, mech)
    r = ok("simulate", limited, "--track", ref_path, "--out", tmp_path / "sim",
           "--kp", "400", "--kd", "40,40,40")
    assert "cut by the torque limit" in r.stdout
    assert "waist: tracking error max" in r.stdout
    summary = json.loads((tmp_path / "sim" / "summary.json").read_text())
    assert summary["mode"] == "track" and summary["kd"] == [40.0, 40.0, 40.0]
    cut = [summary["actuators"][a]["torque_limit_cut"] for a in mech.actuator_names]
    assert any(cut) and all(iv[0] <= iv[1] for c in cut for iv in c)
    assert summary["tracking_error"]["elbow"]["max_abs"] > 0
    _, applied = _table(tmp_path / "sim" / "motors.csv")
    assert np.abs(applied[:, 1:]).max() <= 0.5 * (1 + 1e-12)
    assert (tmp_path / "sim" / "commanded.csv").exists()
    # the motion is a trajectory file report/analyze take as it is
    ok("analyze", limited, tmp_path / "sim" / "trajectory.csv", "--out", tmp_path / "an",
       "--no-plots")


def test_simulate_refuses_existing_folder_and_lists_in_help(tmp_path):
    (tmp_path / "sim").mkdir()
    (tmp_path / "sim" / "keep.txt").write_text("x")
    r = run("simulate", PAPER, "--track", PAPER, "--out", tmp_path / "sim")
    assert r.exit_code == 2
    assert (tmp_path / "sim" / "keep.txt").exists()
    assert "simulate" in run("--help").stdout
