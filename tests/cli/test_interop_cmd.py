"""`grmtool export` and `grmtool import urdf` on the command line (the physics of both is
checked in tests/crosscheck/test_export.py and test_urdf_import.py)."""
from __future__ import annotations

import importlib.metadata
from pathlib import Path
import xml.etree.ElementTree as ET

import pytest

from cli_helpers import PAPER, error_line, ok, run


def _robots_dir():
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or []:
        if str(f).endswith("robots/ur_description/urdf/ur5_robot.urdf"):
            return Path(dist.locate_file(f)).parents[2]
    return None


ROBOTS = _robots_dir()
ARMS = ["ur_description/urdf/ur5_robot.urdf"]
needs_robots = pytest.mark.skipif(ROBOTS is None, reason="example-robot-data is not installed")


@pytest.mark.parametrize("fmt,root", [("urdf", "robot"), ("mjcf", "mujoco")])
def test_export_writes_the_file(tmp_path, fmt, root):
    out = tmp_path / f"paper.{fmt}"
    r = ok("export", PAPER, "--format", fmt, "--out", out)
    assert str(out) in r.stdout.replace("\n", "")
    assert ET.parse(out).getroot().tag == root
    if fmt == "urdf":
        assert "not expressible as URDF mimic" in r.stdout
    assert not list(tmp_path.glob(".*tmp*"))


def test_export_errors(tmp_path):
    line = error_line(run("export", PAPER, "--format", "urdf", "--out", tmp_path))
    assert "is a folder" in line
    line = error_line(run("export", PAPER, "--format", "urdf", "--out", tmp_path / "no" / "x.urdf"))
    assert "does not exist" in line
    r = run("export", PAPER, "--format", "sdf", "--out", tmp_path / "x")
    assert r.exit_code == 2 and "sdf" in r.stderr


@needs_robots
def test_import_then_analyze_on_the_command_line(tmp_path):
    out = tmp_path / "ur5.yaml"
    ok("import", "urdf", ROBOTS / ARMS[0], "--out", out)
    text = out.read_text()
    assert text.startswith("# ur5: imported by `grmtool import urdf`")
    assert "Fixed joints merged" in text and "angle_unit: rad" in text
    traj = tmp_path / "move.csv"
    ok("trajectory", out, "--out", traj, "--end", "10,20,30,40,50,60", "--duration", "0.05")
    ok("analyze", out, traj, "--out", tmp_path / "res")
    assert (tmp_path / "res" / "actuators.csv").exists()


@needs_robots
def test_prismatic_joint_is_refused_naming_it(tmp_path):
    line = error_line(run("import", "urdf", ROBOTS / "panda_description/urdf/panda.urdf",
                          "--out", tmp_path / "panda.yaml"))
    assert "panda_finger_joint1" in line and "prismatic" in line
    assert not (tmp_path / "panda.yaml").exists()




def test_import_urdf_help_lists_its_options():
    out = " ".join(ok("import", "urdf", "--help").stdout.split())
    for opt in ("--out", "--end-effector", "--direct-drive", "--fix"):
        assert opt in out


@needs_robots
def test_import_fix_holds_joints(tmp_path):
    out = tmp_path / "panda.yaml"
    r = ok("import", "urdf", ROBOTS / "panda_description/urdf/panda.urdf", "--out", out,
           "--fix", "panda_finger_joint1", "--fix", "panda_finger_joint2")
    assert "--fix" in " ".join(r.stdout.split())
    ok("graph", out)
    line = error_line(run("import", "urdf", ROBOTS / "panda_description/urdf/panda.urdf",
                          "--out", out, "--fix", "panda_finger"))
    assert "--fix 'panda_finger' is not a joint" in line
