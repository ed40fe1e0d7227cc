"""The reflected inertia each motor sees, in the report (min, max, at the peak-torque
sample, against its rotor), and the ``max_inertia_ratio`` check. Closed form on the
1-dof spur arm: the motor sees J_pinion + J_arm / i² with J_arm about the shoulder axis."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

import grmtool
from grmtool.trajectory import quintic, write_trajectory_csv

from grmtool.cli.app import app

SPUR = Path(__file__).resolve().parents[2] / "mechanisms" / "spur-1dof.yaml"


EXIT = {"pass": 0, "fail": 1, "incomplete": 3}


def run(*args):
    r = CliRunner().invoke(app, [str(a) for a in args])
    assert r.exit_code in EXIT.values(), (r.stdout, r.stderr, r.exception)
    return r

# spur-1dof: arm zz 2.8e-2 about its com 0.2 m from the shoulder axis, mass 2 kg; pinion
# axial 6e-5; teeth 18:90 (i = 5)
J_ARM = 2.8e-2 + 2.0 * 0.2 ** 2
J_PINION = 6.0e-5
REFLECTED = J_PINION + J_ARM / 5.0 ** 2


def _report(tmp_path, **actuator):
    raw = yaml.safe_load(SPUR.read_text())
    raw["actuators"]["M1"].update(actuator)
    tmp_path.mkdir(parents=True, exist_ok=True)
    mech_path = tmp_path / "spur.yaml"
    mech_path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    mech = grmtool.load_mechanism(mech_path)
    traj = quintic(0.5, [0.0], [1.2], rate_hz=200.0)
    traj_path = tmp_path / "traj.csv"
    write_trajectory_csv(traj, traj_path, mech.primary_joint_names)
    r = run("report", mech_path, traj_path, "--out", tmp_path / "rep", "--no-plots")
    data = json.loads((tmp_path / "rep" / "report.json").read_text())
    assert r.exit_code == EXIT[data["status"]]
    md = (tmp_path / "rep" / "report.md").read_text()
    return data["motors"]["M1"], md


def test_reflected_inertia_closed_form(tmp_path):
    m, md = _report(tmp_path)
    inertia = m["inertia"]
    for k in ("min", "max", "at_peak_torque"):
        assert inertia["reflected"][k] == pytest.approx(REFLECTED, rel=1e-12)
        assert inertia["ratio"][k] == pytest.approx((REFLECTED - J_PINION) / J_PINION, rel=1e-12)
    assert inertia["rotor_inertia"] == J_PINION
    assert inertia["rotor_source"] == "axial inertia of pinion"
    assert "max_inertia_ratio" not in m["checks"]
    assert "load / rotor inertia" in md and "no max_inertia_ratio given" in md


def test_inertia_ratio_limit_fails_and_passes(tmp_path):
    ratio = (REFLECTED - J_PINION) / J_PINION          # 72
    m, md = _report(tmp_path / "a", max_inertia_ratio=50.0)
    assert m["checks"]["max_inertia_ratio"]["pass"] is False
    assert m["status"] == "fail" and "max_inertia_ratio exceeded" in m["reasons"]
    # a motor passes only when every limit is checked: generous torque and speed limits
    roomy = {"peak_torque": 1e3, "continuous_torque": 1e3, "max_speed": 1e3}
    m, _ = _report(tmp_path / "b", max_inertia_ratio=100.0, **roomy)
    assert m["checks"]["max_inertia_ratio"]["pass"] is True
    assert m["checks"]["max_inertia_ratio"]["value"] == pytest.approx(ratio, rel=1e-12)
    assert m["status"] == "pass"
    # a rotor inertia given in the file overrides the link's
    m, _ = _report(tmp_path / "c", rotor_inertia=4.0e-5, max_inertia_ratio=100.0, **roomy)
    assert m["inertia"]["rotor_source"] == "rotor_inertia"
    assert m["inertia"]["ratio"]["max"] == pytest.approx((REFLECTED - 4.0e-5) / 4.0e-5, rel=1e-12)
    assert m["status"] == "fail"
