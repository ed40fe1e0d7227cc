"""Mixtures of motions (grmtool.trajectory.mixture): duty-cycle files in analyze and report; lives
and equivalent loads by Miner's rule over the shares of operating time."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from grmtool import load_mechanism
from grmtool.errors import TrajectoryError
from grmtool.trajectory.mixture import mixture_results, read_mixture

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "cli"))
from cli_helpers import error_line, ok, run  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SIZED = ROOT / "mechanisms" / "paper-3dof-sized.yaml"


@pytest.fixture(scope="module")
def duty(tmp_path_factory):
    d = tmp_path_factory.mktemp("mix")
    ok("trajectory", SIZED, "--out", d / "pick.csv", "--via", "60,20,-30", "--return",
       "--duration", "0.4", "--rate", "500")
    ok("trajectory", SIZED, "--out", d / "tool.csv", "--via", "-90,40,10", "--dwell", "0.2",
       "--return", "--duration", "0.7", "--rate", "500")
    f = d / "duty.yaml"
    f.write_text("mixture:\n  - name: pick\n    trajectory: pick.csv\n    share: 0.7\n"
                 "  - name: tool\n    trajectory: tool.csv\n    share: 0.3\n")
    return d, f


def test_analyze_a_mixture(tmp_path, duty):
    d, f = duty
    out = tmp_path / "a"
    r = ok("analyze", SIZED, f, "--out", out, "--no-plots")
    assert "pick: share 0.7" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["grmtool"]["kind"] == "mixture" and [m["name"] for m in s["motions"]] == ["pick", "tool"]
    a = json.loads((out / "pick" / "summary.json").read_text())
    b = json.loads((out / "tool" / "summary.json").read_text())
    for col, v in s["gears"].items():
        assert v["peak"] == max(a["gears"][col]["peak"], b["gears"][col]["peak"])
        assert v["rms"] == pytest.approx(np.sqrt(0.7 * a["gears"][col]["rms"] ** 2
                                                 + 0.3 * b["gears"][col]["rms"] ** 2))
    assert (out / "pick" / "gears.csv").exists() and (out / "tool" / "spectrum_gears.csv").exists()


def test_miner_rule_over_the_mixture(duty):
    """The equivalent cycle: each motion's share of time and revolutions is its share of
    operating time; Σ w F^p over the cycle is the share-weighted sum of the motions'."""
    from grmtool.sizing import loads as ld
    from grmtool.sizing.run import _analyze
    d, f = duty
    mech = load_mechanism(SIZED)
    motions = read_mixture(f)
    parts = {m.name: _analyze(mech, m.trajectory, "rad", "joints") for m in motions}
    res, info = mixture_results(mech, motions, lambda m: parts[m.name])
    total_T = sum(p.t[-1] - p.t[0] for p in parts.values())
    assert res.t[-1] - res.t[0] == pytest.approx(total_T, rel=1e-12)
    u = 0
    gs = mech.gears
    name = gs.names[u]
    w = ld.sample_revolutions(res.joint_angle @ gs.rotation_j[u])
    p = 8.7
    got = np.sum(w * np.abs(res.tangential[name]) ** p) / (res.t[-1] - res.t[0])
    want = 0.0
    for m in motions:
        r = parts[m.name]
        wm = ld.sample_revolutions(r.joint_angle @ gs.rotation_j[u])
        # damage rate per unit of operating time of motion m, weighted by its share
        want += m.share * np.sum(wm * np.abs(r.tangential[name]) ** p) / (r.t[-1] - r.t[0])
    assert got == pytest.approx(want, rel=1e-12)


def test_report_a_mixture(tmp_path, duty):
    """The report over a mixture is written whatever its verdict, and exits by it (these
    quick test motions overspeed M1 and M2 of the shipped sized example: fail, exit 1)."""
    from typer.testing import CliRunner
    from grmtool.cli.app import app
    d, f = duty
    out = tmp_path / "r"
    r = CliRunner().invoke(app, ["report", str(SIZED), str(f), "--out", str(out), "--no-plots"])
    rep = json.loads((out / "report.json").read_text())
    assert rep["status"] == "fail" and r.exit_code == 1, (r.exit_code, r.stdout)
    assert {p for p, v in rep["parts"].items() if v == "fail"} == {"motors.M1", "motors.M2"}
    assert rep["inputs"]["duty_cycle_file"] == str(f)
    assert [m["name"] for m in rep["inputs"]["mixture"]] == ["pick", "tool"]
    assert any("Miner" in w for w in rep["warnings"])


@pytest.mark.parametrize("text, key", [
    ("mixture: []\n", "mixture"),
    ("motions: []\n", "mixture"),
    ("mixture:\n  - name: a\n    trajectory: pick.csv\n    share: 0.5\n", "mixture"),
    ("mixture:\n  - name: a b\n    trajectory: pick.csv\n    share: 1\n", "mixture[0].name"),
    ("mixture:\n  - name: a\n    trajectory: nope.csv\n    share: 1\n", "mixture[0].trajectory"),
    ("mixture:\n  - name: a\n    trajectory: pick.csv\n    share: -1\n", "mixture[0].share"),
    ("mixture:\n  - name: a\n    trajectory: pick.csv\n", "mixture[0].share"),
])
def test_bad_duty_cycle_files(duty, text, key):
    d, _ = duty
    f = d / "bad.yaml"
    f.write_text(text)
    with pytest.raises(TrajectoryError) as e:
        read_mixture(f)
    assert e.value.key == key


def test_bad_duty_cycle_file_cli(tmp_path, duty):
    d, _ = duty
    f = d / "bad2.yaml"
    f.write_text("mixture:\n  - name: a\n    trajectory: pick.csv\n    share: 0.5\n")
    line = error_line(run("analyze", SIZED, f, "--out", tmp_path / "x"))
    assert "add up to" in line and "bad2.yaml" in line
    assert not (tmp_path / "x").exists()
