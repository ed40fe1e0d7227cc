"""`grmtool view`, and the HTML pages `analyze` and `report` write beside their files
(no browser here; tests/view/test_pages_browser.py opens them in Chromium)."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from typer.testing import CliRunner

from grmtool.cli.app import app

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "mechanisms" / "paper-3dof.yaml"
SIZED = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
REACH = ROOT / "mechanisms" / "paper-3dof-reach.csv"
_runner = CliRunner()


def run(*args):
    return _runner.invoke(app, [str(a) for a in args], catch_exceptions=True, prog_name="grmtool")


def ok(*args):
    r = run(*args)
    assert r.exit_code == 0, (r.stdout, r.stderr, r.exception)
    return r


def reported(*args):
    """grmtool report: its exit code is the one its status states (0 pass, 1 fail,
    3 incomplete; the shipped paper-3dof-sized is incomplete: g67 has no contact allowable)."""
    r = run(*args)
    out = Path(str(args[args.index("--out") + 1]) if "--out" in args else str(args[-1]))
    status = json.loads((out / "report.json").read_text())["status"]
    assert r.exit_code == {"pass": 0, "fail": 1, "incomplete": 3}[status], (
        r.exit_code, status, r.stdout, r.stderr, r.exception)
    return r


def error_line(r) -> str:
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    return lines[0]


def every_nth(src: Path, folder: Path, step: int = 10) -> Path:
    """The whole shipped move, every ``step``-th row (a short file spanning all of it)."""
    lines = src.read_text().splitlines()
    out = folder / f"{src.stem}-every{step}.csv"
    out.write_text("\n".join([lines[0]] + lines[1::step]) + "\n")
    return out


def assert_offline(html: str) -> None:
    """Self-contained: no script, style or image fetched from anywhere."""
    assert not re.search(r"<script[^>]+src=", html)
    assert not re.search(r"<link[^>]+href=", html)
    assert len(html) > 3_000_000          # plotly.js itself is embedded
    assert "Plotly.newPlot" in html


def test_view_home_pose_and_png(tmp_path):
    out, png = tmp_path / "paper.html", tmp_path / "paper.png"
    r = ok("view", PAPER, "--out", out, "--png", png)
    assert "home pose" in r.stdout and str(png) in r.stdout
    html = out.read_text(encoding="utf-8")
    assert_offline(html)
    assert "sliders" not in html.split("Plotly.newPlot")[1][:200]
    img = mpimg.imread(png)
    assert img.shape[0] > 400 and img.shape[1] > 400
    assert np.mean(np.any(img[..., :3] < 0.9, axis=-1)) > 0.02    # something is drawn


def test_view_with_trajectory_has_a_slider(tmp_path):
    traj = every_nth(REACH, tmp_path)
    out = tmp_path / "paper.html"
    r = ok("view", PAPER, traj, "--out", out, "--frames", "30")
    assert "30 of 201 poses" in r.stdout
    html = out.read_text(encoding="utf-8")
    assert_offline(html)
    assert len(re.findall(r'"name":"f\d+"', html)) == 30 and '"sliders"' in html


def test_view_trajectory_in_degrees_and_actuator_space(tmp_path):
    traj = tmp_path / "deg.csv"
    traj.write_text("t,waist,shoulder,elbow\n0,0,0,0\n0.1,10,5,3\n0.2,20,10,6\n0.3,30,15,9\n")
    ok("view", PAPER, traj, "--out", tmp_path / "deg.html", "--angle-unit", "deg")
    bad = error_line(run("view", PAPER, traj, "--out", tmp_path / "x.html", "--space", "actuators"))
    assert "deg.csv" in bad


@pytest.mark.parametrize("args, words", [
    ((), "give --out"),
    (("--out", "v.txt"), "does not end in .html"),
    (("--png", "v.jpg"), "does not end in .png"),
    (("--out", "no/such/folder/v.html"), "folder does not exist"),
])
def test_view_errors_are_one_line(tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    line = error_line(run("view", PAPER, *args))
    assert words in line
    assert not list(tmp_path.rglob("*.html"))


def test_view_bad_mechanism_is_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(PAPER.read_text().replace("contact: [-0.08, 0, -0.05]", "contact: [-0.06, 0, -0.05]"))
    line = error_line(run("view", bad, "--out", tmp_path / "v.html"))
    assert "bad.yaml" in line and "g41" in line
    assert not (tmp_path / "v.html").exists()


def test_commands_that_do_not_draw_never_import_plotly():
    code = ("import sys; from grmtool.cli.app import app; from typer.testing import CliRunner;"
            f"r = CliRunner().invoke(app, ['graph', r'{PAPER}', '--json']); assert r.exit_code == 0;"
            "print('plotly' in sys.modules, 'matplotlib' in sys.modules)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.split() == ["False", "False"]


def test_analyze_writes_analysis_html_and_no_plots_skips_it(tmp_path):
    traj = every_nth(REACH, tmp_path)
    ok("analyze", PAPER, traj, "--out", tmp_path / "a")
    page = tmp_path / "a" / "analysis.html"
    html = page.read_text(encoding="utf-8")
    assert_offline(html)
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert summary["pages"] == ["analysis.html"]
    for name in ("M1", "M2", "M3", "g41", "g52", "g67", "g73", "waist", "j7"):
        assert name in html
    assert "torque [N m]" in html and "speed [rad/s]" in html and "power [W]" in html
    assert "radial [N]" in html and "axial [N]" in html and "tilt [N m]" in html
    assert html.index("Checks:") < html.index('id="motors"')          # verdict first
    ok("analyze", PAPER, traj, "--out", tmp_path / "b", "--no-plots")
    assert not (tmp_path / "b" / "analysis.html").exists()


@pytest.mark.slow
def test_a_1e4_sample_analysis_page_stays_under_10_mb(tmp_path):
    traj = tmp_path / "long.csv"
    ok("trajectory", PAPER, "--out", traj, "--end", "40,30,-60", "--duration", "2",
       "--rate", "5000")
    ok("analyze", PAPER, traj, "--out", tmp_path / "a")
    assert json.loads((tmp_path / "a" / "summary.json").read_text())["samples"] == 10_001
    size = (tmp_path / "a" / "analysis.html").stat().st_size
    assert size < 10e6, size


@pytest.fixture(scope="module")
def sized_report(tmp_path_factory) -> Path:
    """One report folder of paper-3dof-sized over the reach (every 10th row)."""
    tmp = tmp_path_factory.mktemp("sized")
    reported("report", SIZED, every_nth(REACH, tmp), "--out", tmp / "r")
    return tmp / "r"


@pytest.mark.slow
def test_report_writes_report_html_with_status_and_reasons(sized_report, tmp_path):
    import shutil
    shutil.copytree(sized_report, tmp_path / "r")
    html = (tmp_path / "r" / "report.html").read_text(encoding="utf-8")
    assert_offline(html)
    assert html.index("Status:") < html.index('id="gears"')
    assert 'class="part pass"' in html
    for name in ("g41", "g73", "waist", "M1", "M3"):
        assert f"{name} <span class=\"badge" in html
    assert "torque-speed duty" in html and 'id="view"' in html
    # the report folder's analysis page is there too
    assert (tmp_path / "r" / "analysis.html").exists()
    # --results in place keeps the analysis files and rewrites report.html
    reported("report", SIZED, "--results", tmp_path / "r")
    assert (tmp_path / "r" / "report.html").exists()


@pytest.mark.slow
def test_report_page_takes_a_top_level_status_and_incomplete_reasons(sized_report):
    """The page reads the status from the report's data dict: the current summary.status,
    or a top-level ``status`` (pass / fail / incomplete); a part's reasons of fail and
    incomplete are listed in the verdict."""
    from grmtool.sizing.report import Report
    from grmtool.view.report_page import report_page, report_status
    data = json.loads((sized_report / "report.json").read_text())
    # the top-level status wins (the shipped sized file is rated in full: pass)
    assert report_status(data) == data["status"] == "pass"
    data["status"] = "incomplete"
    data["motors"]["M2"]["status"] = "incomplete"
    data["motors"]["M2"]["reasons"] = ["no max_power limit given"]
    assert report_status(data) == "incomplete"
    html = report_page(Report(data))
    verdict = html[html.index("Status:"): html.index('id="gears"')]
    assert 'badge incomplete">incomplete' in verdict
    assert "motors.M2" in verdict and "no max_power limit given" in verdict
    assert 'class="part incomplete"' in html
    data["status"] = {"status": "fail"}
    assert report_status(data) == "fail"


@pytest.mark.slow
def test_report_page_lists_failing_parts_first(tmp_path):
    traj = every_nth(REACH, tmp_path)
    weak = tmp_path / "weak.yaml"
    text = SIZED.read_text()
    assert "peak_torque: 25" in text
    weak.write_text(text.replace("peak_torque: 25", "peak_torque: 2", 1))
    r = run("report", weak, traj, "--out", tmp_path / "r")
    assert r.exit_code in (0, 1), (r.stdout, r.stderr)
    html = (tmp_path / "r" / "report.html").read_text(encoding="utf-8")
    verdict = html[html.index("Status:"): html.index('id="gears"')]
    assert 'badge fail">fail' in verdict and "motors.M1" in verdict and "peak" in verdict
    assert 'class="part fail"' in html


SERIAL = """\
name: serial
base: base
end_effector: arm2
links:
  base: {}
  arm1: {mass: 1.0, com: [-0.2, 0, 0], inertia: {xx: 0.001, yy: 0.01, zz: 0.01}}
  arm2: {mass: 1.0, com: [-0.2, 0, 0], inertia: {xx: 0.001, yy: 0.01, zz: 0.01}}
joints:
  q1: {parent: base, child: arm1, dh: {a: 0.4}}
  q2: {parent: arm1, child: arm2, dh: {a: 0.4}}
actuators:
  M1: {joint: q1}
  M2: {joint: q2}
"""


def test_a_planar_robot_without_gears_is_drawn_and_paged(tmp_path):
    """No gears, no secondary links, a flat mechanism: the view, the picture and the
    analysis page still work (nothing assumes the example's parts)."""
    mech = tmp_path / "serial.yaml"
    mech.write_text(SERIAL)
    traj = tmp_path / "serial.csv"
    traj.write_text("t,q1,q2\n" + "".join(f"{0.01 * k},{0.01 * k},{-0.02 * k}\n" for k in range(30)))
    ok("view", mech, traj, "--out", tmp_path / "v.html", "--png", tmp_path / "v.png")
    assert_offline((tmp_path / "v.html").read_text(encoding="utf-8"))
    ok("analyze", mech, traj, "--out", tmp_path / "a")
    html = (tmp_path / "a" / "analysis.html").read_text(encoding="utf-8")
    assert "motor M2 on joint q2" in html and "(no gear pairs)" in html
