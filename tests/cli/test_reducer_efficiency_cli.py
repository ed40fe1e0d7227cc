"""Reducer efficiency through `grmtool analyze` and `report`: reducers.csv gains each
lossy reducer's `<name>.loss`, checks.csv's power_loss includes it, the power residual
stays ~0, summary.json's friction block lists the reducers and the lines' efficiencies."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from cli_helpers import ROOT, error_line, ok, run, short_trajectory

SIZED = ROOT / "mechanisms" / "reducer-arm-sized.yaml"
ETA = {"waist_rv": 0.8, "shoulder_hd": 0.7, "elbow_hd": 1.0}


def table(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.fixture(scope="module")
def lossy(tmp_path_factory):
    folder = tmp_path_factory.mktemp("reducer-eff")
    data = yaml.safe_load(SIZED.read_text())
    for name, eta in ETA.items():
        data["reducers"][name]["efficiency"] = eta
    mech = folder / "reducer-arm-lossy.yaml"
    mech.write_text(yaml.safe_dump(data, sort_keys=False))
    traj = short_trajectory(SIZED, folder)
    out, plain = folder / "lossy", folder / "plain"
    ok("analyze", mech, traj, "--out", out, "--no-plots", "--no-spectra")
    ok("analyze", SIZED, traj, "--out", plain, "--no-plots", "--no-spectra")
    return mech, traj, out, plain


def test_reducers_csv_loss_columns(lossy):
    _, _, out, plain = lossy
    head, red = table(out / "reducers.csv")
    head_p, _ = table(plain / "reducers.csv")
    assert "waist_rv.loss" in head and "shoulder_hd.loss" in head
    assert "elbow_hd.loss" not in head                   # efficiency 1: no loss column
    assert not any(h.endswith(".loss") for h in head_p)
    i = head.index("shoulder_hd.loss")
    assert head[i - 5:i] == [f"shoulder_hd.{k}" for k in ("output_torque", "input_torque",
                                                         "input_speed", "output_speed",
                                                         "housing_torque")]
    losses = red[:, [head.index("waist_rv.loss"), i]]
    assert losses.min() >= 0 and losses.max() > 0
    head_c, c = table(out / "checks.csv")
    assert head_c[-1] == "power_loss"
    np.testing.assert_allclose(c[:, -1], losses.sum(axis=1), rtol=1e-9,
                               atol=1e-12 * c[:, -1].max())      # no other friction here
    s = json.loads((out / "summary.json").read_text())
    assert s["residuals"]["power_residual_relative"] < 1e-10
    fr = s["friction"]
    assert set(fr["reducers"]) == set(ETA)
    assert fr["reducers"]["elbow_hd"]["mean_loss"] == 0.0
    assert fr["reducers"]["elbow_hd"]["mean_efficiency"] == 1.0
    for name in ("waist_rv", "shoulder_hd"):
        r = fr["reducers"][name]
        assert r["nominal_efficiency"] == ETA[name]
        # below 1 and, with the regularisation near zero speed, at least the nominal one
        assert ETA[name] - 1e-9 <= r["mean_efficiency"] < 1.0
    assert fr["lines"]["M_shoulder"]["mean_efficiency"] == fr["reducers"]["shoulder_hd"]["mean_efficiency"]
    assert fr["lines"]["M_elbow"]["mean_efficiency"] == 1.0


@pytest.mark.slow                   # an analysis and a report through the CLI, ~4 s
def test_report_and_no_friction(lossy, tmp_path):
    mech, traj, out, plain = lossy
    ok("analyze", mech, traj, "--out", tmp_path / "off", "--no-plots", "--no-spectra",
       "--no-friction")
    assert (tmp_path / "off" / "reducers.csv").read_text() == (plain / "reducers.csv").read_text()
    r = run("report", mech, traj, "--out", tmp_path / "rep")
    assert r.exit_code in (0, 1), r.stderr            # 1: a verdict 'fail' (short move)
    rep = json.loads((tmp_path / "rep" / "report.json").read_text())
    assert set(rep["reducers"]) == set(ETA)
    # the reducers are sized from their output torque, which the input-side loss leaves
    # as it is here (each loss couple and its reaction lie inside the output's subtree)
    head, red = table(out / "reducers.csv")
    head_p, red_p = table(plain / "reducers.csv")
    for name in ETA:
        key = f"{name}.output_torque"
        want = red_p[:, head_p.index(key)]
        np.testing.assert_allclose(red[:, head.index(key)], want, rtol=0,
                                   atol=1e-9 * np.abs(want).max())


@pytest.mark.parametrize("eta", ["0", "1.5"])
def test_bad_efficiency_is_one_line(tmp_path, eta):
    data = yaml.safe_load(SIZED.read_text())
    data["reducers"]["waist_rv"]["efficiency"] = float(eta)
    mech = tmp_path / "bad.yaml"
    mech.write_text(yaml.safe_dump(data, sort_keys=False))
    line = error_line(run("graph", mech))
    assert "bad.yaml" in line and "reducers.waist_rv.efficiency" in line
