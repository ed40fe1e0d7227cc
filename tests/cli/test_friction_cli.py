"""Friction through the commands: analyze writes the loss columns and summary, its power
residual stays ~0, --no-friction gives the frictionless files; report sizes from the lossy
torques (or the frictionless ones with --no-friction); both compiled engines give the
numpy engine's tables and summary."""
from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import ROOT, ok, run, short_trajectory

sys.path.insert(0, str(ROOT / "tests" / "sizing"))
from test_report_cli import ROTARY  # noqa: E402

FRICTION = ROOT / "mechanisms" / "friction" / "bendix-wrist-friction.yaml"
BENDIX = ROOT / "mechanisms" / "bendix-wrist.yaml"


def table(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("friction-cli")
    traj = short_trajectory(BENDIX, folder)
    outs = {}
    for name, mech, extra in (("lossy", FRICTION, []), ("off", FRICTION, ["--no-friction"]),
                              ("plain", BENDIX, [])):
        outs[name] = folder / name
        ok("analyze", mech, traj, "--out", outs[name], "--no-plots", "--no-spectra", *extra)
    return outs


def test_analyze_writes_losses(runs):
    out = runs["lossy"]
    head, g = table(out / "gears.csv")
    pairs = ["g41", "g56", "g78", "g63", "g83"]
    assert head[-5:] == [f"{p}.loss" for p in pairs]
    assert g[:, -5:].min() >= 0
    head_b, b = table(out / "bearings.csv")
    assert "j1.friction_torque" in head_b and "j1.friction_loss" in head_b
    head_c, c = table(out / "checks.csv")
    assert head_c[-1] == "power_loss"
    loss = c[:, -1]
    assert loss.min() >= 0 and loss.max() > 0
    mesh = g[:, -5:].sum(axis=1)
    bearing = b[:, [i for i, h in enumerate(head_b) if h.endswith(".friction_loss")]].sum(axis=1)
    assert np.all(loss >= mesh + bearing - 1e-9 * loss.max())       # + the rotors
    s = json.loads((out / "summary.json").read_text())
    assert s["residuals"]["power_residual_relative"] < 1e-12
    fr = s["friction"]
    assert set(fr["lines"]) == {"M1", "M2", "M3"}
    for line in fr["lines"].values():
        assert 0.95 < line["mean_efficiency"] < 1.0
    assert fr["fixed_point"]["relative_change"] <= 1e-12


def test_no_friction_equals_the_frictionless_file(runs):
    for name in ("actuators.csv", "gears.csv", "bearings.csv", "checks.csv"):
        assert (runs["off"] / name).read_text() == (runs["plain"] / name).read_text(), name
    off = json.loads((runs["off"] / "summary.json").read_text())
    assert "friction" not in off and off["inputs"]["no_friction"] is True
    _, lossy = table(runs["lossy"] / "actuators.csv")
    _, plain = table(runs["plain"] / "actuators.csv")
    assert np.abs(lossy - plain).max() > 1e-3


def test_friction_model_is_immutable():
    import grmtool
    fm = grmtool.load_mechanism(FRICTION).friction
    for name in ("mesh_efficiency", "couple_dir", "bearing_mu", "rotor_coulomb"):
        with pytest.raises(ValueError):
            getattr(fm, name)[0] = 0.0


@pytest.mark.slow                    # compiles two friction kernels (the default run has
@pytest.mark.exhaustive              # bendix-wrist's in tests/crosscheck/test_friction_compiled.py)
def test_compiled_engines_equal_numpy(tmp_path):
    """Friction runs in both compiled kernels: the same tables (every column, the loss
    columns included, 1e-12 of each column's peak) and the same summary "friction"."""
    traj = short_trajectory(BENDIX, tmp_path)
    outs = {}
    for engine in ("numpy", "generated", "compiled"):
        outs[engine] = tmp_path / engine
        ok("analyze", FRICTION, traj, "--out", outs[engine], "--no-plots", "--no-spectra",
           "--engine", engine)
    for engine in ("generated", "compiled"):
        for name in ("actuators.csv", "gears.csv", "bearings.csv", "checks.csv"):
            head, got = table(outs[engine] / name)
            head_ref, want = table(outs["numpy"] / name)
            assert head == head_ref, name
            scale = np.maximum(np.abs(want).max(axis=0), 1e-300)
            err = np.abs(got - want).max(axis=0) / scale
            # checks.csv's power residual is round-off (~1e-15 of the motor power)
            keep = [i for i, h in enumerate(head) if "residual" not in h]
            assert err[keep].max() <= 1e-12, (engine, name, head[int(np.argmax(err))])
        fr = json.loads((outs[engine] / "summary.json").read_text())["friction"]
        ref = json.loads((outs["numpy"] / "summary.json").read_text())["friction"]
        for pair, v in ref["gear_pairs"].items():
            assert fr["gear_pairs"][pair]["mean_efficiency"] == pytest.approx(
                v["mean_efficiency"], rel=1e-12, abs=1e-14), pair
        for act, v in ref["lines"].items():
            assert fr["lines"][act]["mean_efficiency"] == pytest.approx(
                v["mean_efficiency"], rel=1e-12), act
        assert fr["fixed_point"]["relative_change"] <= 1e-12


def test_report_uses_lossy_torques(tmp_path):
    lossy = tmp_path / "lossy.yaml"
    lossy.write_text(ROTARY.replace("pressure_angle: 20,\n", "pressure_angle: 20, efficiency: 0.9,\n"))
    assert "efficiency: 0.9" in lossy.read_text()
    t = np.linspace(0.0, 2.0, 201)
    peaks = {}
    for speed in (0.5, -0.5):
        traj = tmp_path / f"turn{speed}.csv"
        np.savetxt(traj, np.column_stack([t, speed * t, np.full_like(t, speed), np.zeros_like(t)]),
                   delimiter=",", header="t,turn,turn_d,turn_dd", comments="", fmt="%.17g")
        for name, extra in (("lossy", []), ("off", ["--no-friction"])):
            out = tmp_path / f"{name}{speed}"
            r = run("report", lossy, traj, "--out", out, "--no-plots", *extra)
            assert r.exit_code in (0, 1, 3), r.stderr
            _, a = table(out / "actuators.csv")
            peaks[name, speed] = np.abs(a[:, 1]).max()
    # constant speed: the environment's 80 N m on the table through 20:80 (ratio 4), at
    # eta = 0.9. Turning +: the load drives (back-driven motor, 80/4 eta); turning -: the
    # motor lifts the load (80/4/eta)
    for speed in (0.5, -0.5):
        assert peaks["off", speed] == pytest.approx(80 / 4, rel=1e-9)
    assert peaks["lossy", 0.5] == pytest.approx(80 / 4 * 0.9, rel=1e-9)
    assert peaks["lossy", -0.5] == pytest.approx(80 / 4 / 0.9, rel=1e-9)


def test_sweep_with_and_without_friction(tmp_path):
    """A sweep of a mechanism with friction (the topology kernel under --engine auto) gives the
    lossy metrics; --no-friction gives the frictionless file's."""
    paper = (ROOT / "mechanisms" / "paper-3dof.yaml").read_text()
    lossy = paper.replace("carrier: base,   contact: [-0.08, 0, -0.05],  pressure_angle: 20}",
                          "carrier: base,   contact: [-0.08, 0, -0.05],  pressure_angle: 20,"
                          " efficiency: 0.9}")
    assert lossy != paper
    reach = (ROOT / "mechanisms" / "paper-3dof-reach.csv").read_text().splitlines()
    (tmp_path / "reach.csv").write_text("\n".join(reach[:201]) + "\n")
    tables = {}
    for name, text in (("lossy", lossy), ("plain", paper)):
        (tmp_path / f"{name}.yaml").write_text(text)
        (tmp_path / f"{name}-sweep.yaml").write_text(
            f"name: s\nmechanism: {name}.yaml\ntrajectories: [reach.csv]\nparameters:\n"
            "  - {path: \"gravity[2]\", name: gz, range: {start: -9.81, stop: -5, num: 2}}\n"
            "samples: {method: grid}\nmetrics: [rms_torque]\n")
    for name, sweep, extra in (("lossy", "lossy", []), ("off", "lossy", ["--no-friction"]),
                               ("plain", "plain", [])):
        ok("sweep", tmp_path / f"{sweep}-sweep.yaml", "--out", tmp_path / name, "--workers", "0",
           "--no-plot", "--format", "csv", *extra)
        head, *rows = list(csv.reader(open(tmp_path / name / "results.csv")))
        cols = [i for i, h in enumerate(head) if h.startswith("rms_torque.")]
        tables[name] = np.array([[float(r[i]) for i in cols] for r in rows])
    assert np.array_equal(tables["off"], tables["plain"])
    assert np.abs(tables["lossy"] - tables["plain"]).max() > 1e-3 * np.abs(tables["plain"]).max()


def test_fingerprint_sees_friction_but_not_its_absence():
    """A file without friction keys keeps its fingerprint (the golden outputs check the
    values); any friction key that changes a result is seen."""
    import grmtool
    from grmtool.model.fingerprint import mechanism_fingerprint
    from grmtool.schema import load_spec
    plain, lossy = load_spec(BENDIX)[0], load_spec(FRICTION)[0]
    assert mechanism_fingerprint(plain) != mechanism_fingerprint(lossy)
    assert grmtool.load_mechanism(BENDIX).fingerprint == mechanism_fingerprint(plain)
    data = plain.model_dump()
    data["gears"]["g41"]["efficiency"] = 0.99
    from grmtool.schema import MechanismSpec
    assert mechanism_fingerprint(MechanismSpec.model_validate(data)) != mechanism_fingerprint(plain)
    data["gears"]["g41"]["efficiency"] = None
    assert mechanism_fingerprint(MechanismSpec.model_validate(data)) == mechanism_fingerprint(plain)


def test_duty_cycle_with_friction(tmp_path):
    """A duty-cycle file (several motions) with friction: each motion's folder has the
    loss columns, and the report over the mixture runs on the lossy loads."""
    d = tmp_path
    sized = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
    text = sized.read_text()
    lossy = d / "lossy.yaml"
    lossy.write_text(text.replace("\nactuators:", "\nfriction_speed_scale: 0.02\nactuators:", 1)
                     .replace("  M1: {joint: j4", "  M1: {friction: {coulomb: 0.05}, joint: j4", 1))
    assert grmtool_has_friction(lossy)
    ok("trajectory", sized, "--out", d / "pick.csv", "--via", "60,20,-30", "--return",
       "--duration", "0.4", "--rate", "200")
    ok("trajectory", sized, "--out", d / "tool.csv", "--via", "-90,40,10", "--return",
       "--duration", "0.5", "--rate", "200")
    duty = d / "duty.yaml"
    duty.write_text("mixture:\n  - name: pick\n    trajectory: pick.csv\n    share: 0.7\n"
                    "  - name: tool\n    trajectory: tool.csv\n    share: 0.3\n")
    ok("analyze", lossy, duty, "--out", d / "a", "--no-plots")
    for motion in ("pick", "tool"):
        head, c = table(d / "a" / motion / "checks.csv")
        assert head[-1] == "power_loss" and c[:, -1].max() > 0
    r = run("report", lossy, duty, "--out", d / "r", "--no-plots")
    assert r.exit_code in (0, 1, 3), r.stderr


def grmtool_has_friction(path) -> bool:
    import grmtool
    return grmtool.load_mechanism(path).has_friction


def test_self_locking_is_reported(tmp_path):
    """Bearing friction that grows faster than the load it causes has no fixed point: mu
    0.9 on a 300 mm shoulder bearing, whose load is the mesh force t that its friction
    raises (r_arm t = load + mu P d/2, P ~ 1.4 |t|: a loop gain ~ 2). The API warns, and
    analyze says so on stderr and in summary.json."""
    import warnings
    import grmtool
    spur = (ROOT / "mechanisms" / "spur-1dof.yaml").read_text()
    text = spur.replace("dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0}}",
                        "dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0},"
                        " bearing: {friction: {mu: 0.9, diameter: 0.3}}}")
    assert text != spur
    path = tmp_path / "locked.yaml"
    path.write_text(text)
    mech = grmtool.load_mechanism(path)
    q = np.full((5, 1), 0.3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        grmtool.inverse_dynamics(mech, q, np.ones_like(q), np.zeros_like(q))
    assert any("did not converge" in str(w.message) for w in caught)
    traj = tmp_path / "t.csv"
    t = np.linspace(0, 0.1, 11)
    np.savetxt(traj, np.column_stack([t, 0.3 + t, np.ones_like(t), np.zeros_like(t)]),
               delimiter=",", header="t,shoulder,shoulder_d,shoulder_dd", comments="")
    r = ok("analyze", path, traj, "--out", tmp_path / "out", "--no-plots", "--no-spectra")
    assert "self-locking" in r.stderr
    assert "RuntimeWarning" not in r.stderr and r.stderr.count("did not converge") <= 1
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert "warning" in s["friction"]["fixed_point"]
    assert any("self-locking" in w for w in s["warnings"])
