"""Reducer selection (sizing/reducers.py) against closed forms on a duty cycle of two
constant-speed, constant-torque segments, and `grmtool report` end to end on the shipped
reducer arm (both forms: trajectory and --results), reducers.csv and its absence."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from grmtool.cli.app import app
from grmtool.schema.sizing import ReducerCatalogueSpec
from grmtool.sizing.reducers import size_reducer

ROOT = Path(__file__).resolve().parents[2]
ARM = ROOT / "mechanisms" / "reducer-arm-sized.yaml"
PICK = ROOT / "mechanisms" / "reducer-arm-pick.csv"
SPUR = ROOT / "mechanisms" / "spur-1dof.yaml"
SWING = ROOT / "mechanisms" / "spur-1dof-swing.csv"
_runner = CliRunner()

CAT = dict(rated_torque=100.0, rated_input_speed=2000 * math.pi / 30, rated_life=7000.0,
           life_basis="L50", repeated_peak_torque=200.0, momentary_peak_torque=400.0,
           max_input_speed_average=3000 * math.pi / 30, max_input_speed_peak=6000 * math.pi / 30)


def _duty(N=60_001, T1=60.0, T2=-30.0, n1=1.0, n2=-0.5, t1=2.0, t2=3.0, pause=1.0):
    """Output speed n1 for t1 at torque T1, then n2 for t2 at T2, then a pause (n = 0,
    T = 0): samples of t, torque, output angle and speed. The speed changes on samples
    (dt = 1e-4 s), so the sampled angle is exact and its revolutions too; the torque's
    step shares a sample between two segments, hence T_av to 1e-4 only."""
    t = np.linspace(0.0, t1 + t2 + pause, N)
    speed = np.where(t < t1, n1, np.where(t < t1 + t2, n2, 0.0))
    torque = np.where(t < t1, T1, np.where(t < t1 + t2, T2, 0.0))
    angle = np.where(t < t1, n1 * t, np.where(t < t1 + t2, n1 * t1 + n2 * (t - t1),
                                             n1 * t1 + n2 * t2))
    return t, torque, angle, speed


@pytest.mark.parametrize("kind,p", [("strain_wave", 3.0), ("cycloidal", 10.0 / 3.0)])
def test_closed_form_duty_cycle(kind, p):
    T1, T2, n1, n2, t1, t2, pause, N_ratio = 60.0, -30.0, 1.0, -0.5, 2.0, 3.0, 1.0, -80.0
    t, torque, angle, speed = _duty(T1=T1, T2=T2, n1=n1, n2=n2, t1=t1, t2=t2, pause=pause)
    part = size_reducer("r", kind, N_ratio, ReducerCatalogueSpec(**CAT), 20000.0, "test", t,
                        torque, angle, speed, N_ratio * speed)
    w1, w2 = abs(n1) * t1, abs(n2) * t2
    t_av = ((w1 * abs(T1) ** p + w2 * abs(T2) ** p) / (w1 + w2)) ** (1 / p)
    n_av = abs(N_ratio) * (w1 + w2) / (t1 + t2 + pause)
    assert part["torque"]["average"] == pytest.approx(t_av, rel=1e-4)
    assert part["input_speed"]["average"] == pytest.approx(n_av, rel=1e-9)
    assert part["input_speed"]["peak"] == pytest.approx(abs(N_ratio * n1), rel=1e-12)
    life = CAT["rated_life"] * (CAT["rated_torque"] / t_av) ** p * (CAT["rated_input_speed"] / n_av)
    assert part["life_hours"] == pytest.approx(life, rel=1e-3)
    # the required rated torque gives exactly the required life
    req = part["required_rated_torque"]
    life_req = CAT["rated_life"] * (req / part["torque"]["average"]) ** p * (
        CAT["rated_input_speed"] / part["input_speed"]["average"])
    assert life_req == pytest.approx(20000.0, rel=1e-12)
    assert part["checks"]["repeated_peak_torque"]["value"] == pytest.approx(abs(T1))
    assert part["status"] == ("pass" if life >= 20000.0 else "fail")
    assert part["life_exponent"] == p and part["life_basis"] == "L50"


def test_fail_and_incomplete():
    t, torque, angle, speed = _duty(T1=250.0)
    cat = ReducerCatalogueSpec(**CAT)
    part = size_reducer("r", "strain_wave", -80.0, cat, 20000.0, "test", t, torque, angle,
                        speed, -80.0 * speed)
    assert part["status"] == "fail"
    assert part["checks"]["repeated_peak_torque"]["status"] == "fail"
    assert part["checks"]["momentary_peak_torque"]["status"] == "pass"
    assert any("repeated_peak_torque" in r for r in part["reasons"])
    # no kind: no life exponent -> incomplete, and the missing key is named
    part = size_reducer("r", None, -80.0, cat, 20000.0, "test", *_duty()[0:4],
                        -80.0 * _duty()[3])
    assert part["status"] == "incomplete" and "reducers.r.kind" in part["missing"]
    # no catalogue at all
    part = size_reducer("r", "cycloidal", -80.0, None, 20000.0, "test", *_duty()[0:4],
                        -80.0 * _duty()[3])
    assert part["status"] == "incomplete"
    assert "reducers.r.catalogue.rated_torque" in part["missing"]


def _run(*args):
    return _runner.invoke(app, [str(a) for a in args])


def test_report_on_the_shipped_reducer_arm(tmp_path):
    out = tmp_path / "rep"
    r = _run("report", ARM, PICK, "--out", out, "--no-plots")
    data = json.loads((out / "report.json").read_text())
    assert r.exit_code == {"pass": 0, "fail": 1, "incomplete": 3}[data["status"]], r.stdout
    assert data["status"] == "pass"
    assert set(data["reducers"]) == {"waist_rv", "shoulder_hd", "elbow_hd"}
    assert data["summary"]["reducers"] == {"pass": 3, "fail": 0, "incomplete": 0}
    hd = data["reducers"]["shoulder_hd"]
    assert hd["life_exponent"] == 3.0 and data["reducers"]["waist_rv"]["life_exponent"] == pytest.approx(10 / 3)
    md = (out / "report.md").read_text()
    assert "## Reducers" in md and "shoulder_hd" in md
    # reducers.csv beside the analysis tables; its output torque is the report's peak
    header = (out / "reducers.csv").read_text().splitlines()[0].split(",")
    assert header[:6] == ["t", "waist_rv.output_torque", "waist_rv.input_torque",
                          "waist_rv.input_speed", "waist_rv.output_speed", "waist_rv.housing_torque"]
    table = np.loadtxt(out / "reducers.csv", delimiter=",", skiprows=1)
    k = header.index("shoulder_hd.output_torque")
    assert np.abs(table[:, k]).max() == pytest.approx(hd["torque"]["peak"], rel=1e-9)
    # input speed = N x output speed (the columns, as written)
    ki, ko = header.index("shoulder_hd.input_speed"), header.index("shoulder_hd.output_speed")
    np.testing.assert_allclose(table[:, ki], -100.0 * table[:, ko], rtol=1e-8, atol=1e-8)
    # the --results form reads reducers.csv back and gives the same numbers
    r2 = _run("report", ARM, "--results", out, "--out", tmp_path / "rep2", "--no-plots")
    assert r2.exit_code == 0, r2.stdout
    again = json.loads((tmp_path / "rep2" / "report.json").read_text())
    for name, part in data["reducers"].items():
        assert again["reducers"][name]["torque"]["average"] == pytest.approx(
            part["torque"]["average"], rel=1e-8)
        assert again["reducers"][name]["life_hours"] == pytest.approx(part["life_hours"], rel=1e-7)


def test_no_reducers_csv_without_reducers(tmp_path):
    r = _run("analyze", SPUR, SWING, "--out", tmp_path / "a", "--no-plots")
    assert r.exit_code == 0, r.stdout
    assert not (tmp_path / "a" / "reducers.csv").exists()
    assert "reducers" not in json.loads((tmp_path / "a" / "summary.json").read_text())


@pytest.mark.slow                    # compiles kernels
def test_compiled_engine_gives_numpys_reducers_csv(tmp_path):
    """The compiled kernels have the reducers (dynamics/emit_loads.py reducer_couples):
    --engine compiled writes the reducers.csv that numpy writes, to round-off."""
    import numpy as np
    r = _run("analyze", ARM, PICK, "--out", tmp_path / "a", "--engine", "compiled", "--no-plots")
    assert r.exit_code == 0, r.stdout
    r = _run("analyze", ARM, PICK, "--out", tmp_path / "b", "--engine", "numpy", "--no-plots")
    assert r.exit_code == 0, r.stdout
    got = np.genfromtxt(tmp_path / "a" / "reducers.csv", delimiter=",", names=True)
    want = np.genfromtxt(tmp_path / "b" / "reducers.csv", delimiter=",", names=True)
    assert got.dtype.names == want.dtype.names
    for k in want.dtype.names:
        scale = max(np.abs(want[k]).max(), 1e-300)
        assert np.abs(got[k] - want[k]).max() <= 1e-9 * scale, k


def test_graph_lists_the_reducers():
    r = _run("graph", ARM, "--json")
    assert r.exit_code == 0
    data = json.loads(r.stdout)
    assert data["reducers"]["elbow_hd"] == {
        "input": "wg_elbow", "output": "forearm", "housing": "upper_arm", "kind": "strain_wave",
        "ratio": -80.0, "fundamental_circuit": ["elbow", "elbow_motor"]}
    assert [l["gear_pairs"] for l in data["transmission_lines"]][:3] == [
        ["waist_rv"], ["shoulder_hd"], ["elbow_hd"]]
    assert data["structure_symbolic"][1][1] == "e_shoulder_hd"
