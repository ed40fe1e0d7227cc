"""`grmtool report`: end to end on a 1-dof mechanism whose numbers are textbook ones, both
forms (trajectory / --results), the report folder, and one-line errors for bad input."""
from __future__ import annotations

import json
import re
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import grmtool
from grmtool.cli.app import app

ROOT = Path(__file__).resolve().parents[2]
SIZED = ROOT / "mechanisms" / "paper-3dof-sized.yaml"
PAPER = ROOT / "mechanisms" / "paper-3dof.yaml"
REACH = ROOT / "mechanisms" / "paper-3dof-reach.csv"
_runner = CliRunner()

ROTARY = """\
name: rotary-1dof
description: a turntable on a vertical axis driven by a base pinion; constant load torque
angle_unit: deg
gravity: [0, 0, -9.81]
base: base
end_effector: table
links:
  base: {}
  table:  {mass: 2.0, com: [0, 0, 0], inertia: {xx: 0.01, yy: 0.01, zz: 0.02}}
  pinion: {mass: 0.3, com: [0, 0, 0], inertia: {axial: 2.0e-5, transverse: 3.0e-5}}
joints:
  turn:  {parent: base, child: table,  dh: {a: 0, alpha: 0, d: 0, theta: 0},
          bearing: {offset: -0.04, pair: [{type: deep-groove, at: -0.02, C: 5000, C0: 3000, f0: 14, locating: true},
                                          {type: deep-groove, at: 0.02, C: 5000, C0: 3000, f0: 14}]}}
  motor: {parent: base, child: pinion, dh: {a: 0.1, alpha: 0, d: -0.04, theta: -90},
          bearing: {moment: {type: four-point-contact, pitch_diameter: 0.03, C: 8000, C0: 8000}}}
gears:
  g: {links: [pinion, table], teeth: [20, 80], carrier: base, contact: [0, -0.08, -0.04], pressure_angle: 20,
      module: 0.002, face_width: 0.02, material: {preset: through-hardened, hardness: 300}}
actuators:
  M1: {joint: motor, peak_torque: 25, continuous_torque: 22, max_speed: 5, max_power: 50}
load: {moment: [0, 0, 80]}
"""


def run(*args):
    return _runner.invoke(app, [str(a) for a in args], catch_exceptions=True, prog_name="grmtool")


def ok(*args):
    r = run(*args)
    assert r.exit_code == 0, (r.exit_code, r.stdout, r.stderr, r.exception)
    return r


def error_line(r) -> str:
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr, r.exception)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    return lines[0]


def listing(folder: Path) -> list[str]:
    return sorted(p.name for p in Path(folder).iterdir())


@pytest.fixture
def rotary(tmp_path) -> tuple[Path, Path]:
    mech = tmp_path / "rotary.yaml"
    mech.write_text(ROTARY)
    t = np.linspace(0.0, 2.0, 201)
    traj = tmp_path / "turn.csv"
    np.savetxt(traj, np.column_stack([t, 0.5 * t, np.full_like(t, 0.5), np.zeros_like(t)]),
               delimiter=",", header="t,turn,turn_d,turn_dd", comments="", fmt="%.17g")
    return mech, traj


@pytest.fixture
def reach(tmp_path) -> Path:
    lines = REACH.read_text().splitlines()
    out = tmp_path / "reach.csv"
    out.write_text("\n".join(lines[:301]) + "\n")
    return out


def test_end_to_end_textbook_numbers(tmp_path, rotary):
    """A turntable on a vertical axis (gravity along the joint axis, centre of mass on
    it) turning at a constant 0.5 rad/s against a constant 80 N m load torque, driven by a
    20-tooth pinion (m = 2 mm) meshing with an 80-tooth gear (r = 80 mm), b = 20 mm,
    through-hardened steel 300 HB, default sizing settings (20 000 h, cut teeth, Q_v 8).

    Loads (no acceleration): W_t = 80/0.080 = 1000 N; motor torque 1000 · 0.020 = 20 N m
    at 4 · 0.5 = 2 rad/s, power 40 W. Pitch-line speed V = 2 · 0.020 = 0.04 m/s.
    Lewis (pinion): K_v = (6.1 + 0.04)/6.1 = 1.006557, σ = 1006.557/(0.02 · 0.002 · 0.322)
      = 78.149 MPa, n = 248.2/78.149 = 3.1760.
    AGMA contact (pinion): K_v = ((70.72221 + √8)/70.72221)^0.629961 = 1.025011,
      K_H = 1.166883, Z_I = 0.128558, Z_E = 189.81 √MPa:
      σ_H = 189.81e3 √(1000 · 1.025011 · 1.166883/(0.040 · 0.020 · 0.128558)) = 647.30 MPa;
      N = 4 rad/2π · (20 000 h · 3600/2 s) = 2.29183e7, Z_N = 1.4488 N^-0.023 = 0.981125,
      S_H = 866 · 0.981125/647.30 = 1.31261.
    Bearings of the table joint, centred in the gear plane (bearing offset −0.04 m), two
    deep-groove bearings at ±20 mm: the mesh force W_t/cos 20° = 1064.178 N is shared
    equally, 532.089 N each; no tilt; the locating one carries the weight 2 · 9.81 =
    19.62 N, f0 Fa/C0 = 0.0916 → e = 0.19 > Fa/Fr = 0.037: P = Fr = 532.089 N.
    L10 = (5000/532.089)³ = 829.77 10⁶ rev at 0.5 rad/s = 286.479 rev/h: L10h = 2.8964e6 h;
    s0 = 3000/532.089 = 5.6382."""
    mech, traj = rotary
    out = tmp_path / "out"
    r = ok("report", mech, traj, "--out", out, "--no-plots")
    assert "sizing: pass" in r.stdout
    d = json.loads((out / "report.json").read_text())
    assert d["grmtool"] == {"kind": "report", "version": 1}
    g = d["gears"]["g"]
    assert g["loads"]["tangential"]["peak"] == pytest.approx(1000.0, rel=1e-9)
    assert g["loads"]["tangential"]["equivalent_bending"] == pytest.approx(1000.0, rel=1e-9)
    assert g["loads"]["pitch_line_speed_max"] == pytest.approx(0.04, rel=1e-9)
    j = g["rating"]["gears"]["j"]
    assert j["lewis_stress"] == pytest.approx(78.149e6, rel=1e-5)
    assert j["lewis_safety"] == pytest.approx(3.1760, rel=1e-4)
    (flank,) = j["flanks"].values()
    assert flank["contact_stress"] == pytest.approx(647.30e6, rel=1e-5)
    assert flank["cycles"] == pytest.approx(2.29183e7, rel=1e-5)
    assert flank["contact_safety"] == pytest.approx(1.31261, rel=1e-5)
    b = d["bearings"]["turn"]
    assert b["reaction"]["tilt"]["peak"] == pytest.approx(0.0, abs=1e-9)
    b1, b2 = b["bearings"]["1"], b["bearings"]["2"]
    assert b1["radial"]["peak"] == pytest.approx(532.089, rel=1e-6)
    assert b2["radial"]["peak"] == pytest.approx(532.089, rel=1e-6)
    assert b1["axial"]["peak"] == pytest.approx(19.62, rel=1e-9) and b2["axial"]["peak"] == 0.0
    assert b1["P_mean"] == pytest.approx(532.089, rel=1e-6)
    assert b1["L10h"] == pytest.approx(2.8964e6, rel=1e-4)
    assert b1["s0"] == pytest.approx(5.6382, rel=1e-4)
    m = d["motors"]["M1"]
    assert m["torque"]["peak"] == pytest.approx(20.0, rel=1e-9)
    assert m["torque"]["rms"] == pytest.approx(20.0, rel=1e-9)
    assert m["speed"]["peak"] == pytest.approx(2.0, rel=1e-9)
    assert m["power"]["peak"] == pytest.approx(40.0, rel=1e-9)
    assert m["status"] == "pass" and d["summary"]["status"] == "pass"
    assert d["not_sized"]["bearings"] == [] and d["status"] == "pass"
    assert d["parts"] == {"gears.g": "pass", "bearings.turn": "pass", "bearings.motor": "pass",
                          "motors.M1": "pass"}
    # the analysis is in the folder too, with every joint's angle
    files = listing(out)
    for f in ("actuators.csv", "gears.csv", "bearings.csv", "checks.csv", "joints.csv",
              "summary.json", "report.json", "report.md"):
        assert f in files
    md = (out / "report.md").read_text()
    assert "## Gear pairs" in md and "## Bearings" in md and "## Motors" in md and "## Methods" in md


def test_results_form_reuses_an_analysis_folder(tmp_path, rotary):
    """`report --results DIR` reads the CSVs back (10 digits) and gives the same numbers;
    the analysis files stay byte for byte, the report files are added beside them."""
    mech, traj = rotary
    direct, ana = tmp_path / "direct", tmp_path / "ana"
    ok("report", mech, traj, "--out", direct, "--no-plots")
    ok("analyze", mech, traj, "--out", ana, "--no-plots")
    before = {p.name: p.read_bytes() for p in ana.iterdir()}
    ok("report", mech, "--results", ana, "--no-plots")
    after = listing(ana)
    assert after == sorted(list(before) + ["report.json", "report.md"])
    assert all((ana / n).read_bytes() == b for n, b in before.items())
    a = json.loads((direct / "report.json").read_text())
    b = json.loads((ana / "report.json").read_text())
    assert b["inputs"]["results"] == str(ana)
    for path in (("gears", "g", "rating", "gears", "j", "lewis_stress"),
                 ("bearings", "turn", "bearings", "1", "L10h"),
                 ("motors", "M1", "torque", "rms")):
        x, y = a, b
        for k in path:
            x, y = x[k], y[k]
        assert y == pytest.approx(x, rel=1e-8)
    # again, in place: the old report is replaced, no --force needed
    ok("report", mech, "--results", ana, "--no-plots")
    assert listing(ana) == after
    # or into another folder: only the report files
    other = tmp_path / "other"
    ok("report", mech, "--results", ana, "--out", other, "--no-plots")
    assert listing(other) == ["report.json", "report.md"]
    line = error_line(run("report", mech, "--results", ana, "--out", other, "--no-plots"))
    assert "--force" in line
    ok("report", mech, "--results", ana, "--out", other, "--no-plots", "--force")


def bending_only_copy(folder: Path) -> Path:
    """mechanisms/paper-3dof-sized.yaml with its plastic wrist bevels rated on bending
    only (the presets' own data: no contact_allowable)."""
    text = re.sub(r", contact_allowable: [0-9.e+]+", "", SIZED.read_text(encoding="utf-8"))
    assert "contact_allowable" not in text.split("gears:", 1)[1].split("actuators:", 1)[0]
    path = folder / "paper-3dof-bending-only.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_shipped_sized_example_passes(tmp_path, reach):
    """mechanisms/paper-3dof-sized.yaml: every gear, bearing and motor is rated and
    checked, and passes: exit 0."""
    out = tmp_path / "rep"
    r = run("report", SIZED, reach, "--out", out, "--no-plots")
    assert r.exit_code == 0, (r.stdout, r.stderr)
    d = json.loads((out / "report.json").read_text())
    assert d["status"] == "pass" and d["incomplete"] == []
    assert set(d["parts"].values()) == {"pass"} and len(d["parts"]) == 4 + 7 + 3


def test_shipped_sized_example_bending_only(tmp_path, reach):
    """The shipped sized example with its plastic wrist bevels rated on bending only: the
    report is written, and says `incomplete` (exit 3) naming the key each of them lacks."""
    out = tmp_path / "rep"
    r = run("report", bending_only_copy(tmp_path), reach, "--out", out, "--no-plots")
    assert r.exit_code == 3, (r.stdout, r.stderr)
    d = json.loads((out / "report.json").read_text())
    assert set(d["gears"]) == {"g41", "g52", "g67", "g73"}
    assert set(d["bearings"]) == {"waist", "shoulder", "elbow", "j4", "j5", "j6", "j7"}
    assert set(d["motors"]) == {"M1", "M2", "M3"}
    assert d["summary"]["failing"] == [] and d["status"] == d["summary"]["status"] == "incomplete"
    assert d["incomplete"] == [
        {"part": f"gears.{g}", "missing": [f"gears.{g}.material.contact_allowable"],
         "reasons": ["neither material has a contact rating (contact_allowable): the flanks"
                     " (pitting) are not checked"]} for g in ("g67", "g73")]
    assert [k for k, v in d["parts"].items() if v != "pass"] == ["gears.g67", "gears.g73"]
    assert ("sizing: incomplete — not checked: gears.g67 (lacks"
            " gears.g67.material.contact_allowable); gears.g73 (lacks"
            " gears.g73.material.contact_allowable)") in " ".join(r.stdout.split())
    md = (out / "report.md").read_text()
    assert "Status: **incomplete** (gears: 2 pass, 2 incomplete; bearings: 7 pass; motors: 3 pass)" in md
    assert ("- gears.g67: neither material has a contact rating (contact_allowable): the flanks"
            " (pitting) are not checked (lacks `gears.g67.material.contact_allowable`)") in md


def test_plots_written_and_linked(tmp_path, rotary):
    """One PNG per gear pair, sized joint and motor, linked from report.md."""
    out = tmp_path / "rep"
    ok("analyze", *rotary, "--out", out, "--no-plots")
    ok("report", rotary[0], "--results", out)
    d = json.loads((out / "report.json").read_text())
    pngs = [f for f in listing(out) if f.startswith("report_") and f.endswith(".png")]
    assert sorted(pngs) == ["report_bearing_motor.png", "report_bearing_turn.png",
                            "report_gear_g.png", "report_motor_M1.png"]
    assert sorted(d["plots"]) == sorted(pngs)
    md = (out / "report.md").read_text()
    for f in pngs:
        assert f"]({f})" in md
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mechanism_without_sizing_keys(tmp_path, reach):
    """paper-3dof has no sizing keys: the report still reduces the loads; gears and motors
    are incomplete, no bearing is sized."""
    out = tmp_path / "rep"
    r = run("report", PAPER, reach, "--out", out, "--no-plots")
    assert r.exit_code == 3, (r.stdout, r.stderr)
    d = json.loads((out / "report.json").read_text())
    assert d["status"] == "incomplete" and len(d["incomplete"]) == 4 + 7 + 3
    assert {"part": "gears.g41", "missing": ["gears.g41.face_width", "gears.g41.material"],
            "reasons": ["no material given: stresses only, no allowables",
                        "no face_width given: required sizes only"]} in d["incomplete"]
    assert {"part": "bearings.waist", "missing": ["joints.waist.bearing"],
            "reasons": ["no bearing arrangement given (bearing: moment, pair or single)"]} \
        in d["incomplete"]
    assert {"part": "motors.M1", "missing": ["actuators.M1.peak_torque",
                                             "actuators.M1.continuous_torque",
                                             "actuators.M1.max_speed"],
            "reasons": [f"{k} not checked: no limit given" for k in
                        ("peak_torque", "continuous_torque", "max_speed")]} in d["incomplete"]
    assert "sizing: incomplete — not checked: gears.g41 (lacks gears.g41.face_width," \
        " gears.g41.material)" in " ".join(r.stdout.split())
    assert "Status: **incomplete**" in (out / "report.md").read_text()
    assert all(g["status"] == "incomplete" for g in d["gears"].values())
    assert all(m["status"] == "incomplete" for m in d["motors"].values())
    assert d["bearings"] == {} and len(d["not_sized"]["bearings"]) == 7
    assert d["gears"]["g41"]["loads"]["tangential"]["peak"] > 0


def test_exit_codes_pass_fail_incomplete(tmp_path, rotary):
    """0 when every part is checked and passes, 1 when one fails, 3 when one lacks its
    data (the report is written in all three); a doubted motor speed is said out loud."""
    mech, traj = rotary
    out = tmp_path / "a"
    assert run("report", mech, traj, "--out", out, "--no-plots").exit_code == 0
    failing = _mutated(tmp_path, "continuous_torque: 22", "continuous_torque: 15")
    r = run("report", failing, traj, "--out", tmp_path / "b", "--no-plots")
    assert r.exit_code == 1, (r.stdout, r.stderr)
    d = json.loads((tmp_path / "b" / "report.json").read_text())
    assert d["status"] == "fail" and d["summary"]["failing"] == ["motors.M1"]
    assert "sizing: fail — failing: motors.M1" in r.stdout
    assert "Status: **fail**" in (tmp_path / "b" / "report.md").read_text()
    partial = _mutated(tmp_path, "continuous_torque: 22, ", "")
    r = run("report", partial, traj, "--out", tmp_path / "c", "--no-plots")
    assert r.exit_code == 3, (r.stdout, r.stderr)
    d = json.loads((tmp_path / "c" / "report.json").read_text())
    assert d["incomplete"] == [{"part": "motors.M1", "missing": ["actuators.M1.continuous_torque"],
                                "reasons": ["continuous_torque not checked: no limit given"]}]
    assert "sizing: incomplete — not checked: motors.M1 (lacks actuators.M1.continuous_torque)" \
        in " ".join(r.stdout.split())
    rpm = _mutated(tmp_path, "max_speed: 5,", "max_speed: 3000,")
    r = run("report", rpm, traj, "--out", tmp_path / "d", "--no-plots")
    assert r.exit_code == 0, (r.stdout, r.stderr)
    d = json.loads((tmp_path / "d" / "report.json").read_text())
    msg = ("3000 rad/s (28648 rpm) is faster than a robot motor turns (above 2000 rad/s = 19099"
           " rpm): was it given in rpm? max_speed is in rad/s (3000 rpm = 314.2 rad/s)")
    assert d["motors"]["M1"]["warnings"] == [msg]
    assert f"actuators.M1.max_speed: {msg}" in d["warnings"]
    assert msg in " ".join(r.stdout.split())


PAIR = ("pair: [{type: deep-groove, at: -0.02, C: 5000, C0: 3000, f0: 14, locating: true},\n"
        "                                          {type: deep-groove, at: 0.02, C: 5000, C0: 3000, f0: 14}]")


def test_load_factor_fw_multiplies_P_for_the_life(tmp_path, rotary):
    """fw = 1.5 on both bearings of the pair: P_mean 1.5 x 532.089 N, L10h / 1.5^3, s0 as
    without it (catalogues apply f_w to the life; the static check uses P0 as it is)."""
    mech, traj = rotary
    ok("report", mech, traj, "--out", tmp_path / "a", "--no-plots")
    f = _mutated(tmp_path, PAIR, PAIR.replace("f0: 14}", "f0: 14, fw: 1.5}")
                 .replace("f0: 14, locating", "f0: 14, fw: 1.5, locating"))
    ok("report", f, traj, "--out", tmp_path / "b", "--no-plots")
    a = json.loads((tmp_path / "a" / "report.json").read_text())["bearings"]["turn"]["bearings"]["1"]
    b = json.loads((tmp_path / "b" / "report.json").read_text())["bearings"]["turn"]["bearings"]["1"]
    assert a["fw"] == 1.0 and b["fw"] == 1.5
    assert b["P_mean"] == pytest.approx(1.5 * 532.089, rel=1e-6)
    assert b["L10h"] == pytest.approx(2.8964e6 / 1.5 ** 3, rel=1e-4)
    assert b["s0"] == pytest.approx(a["s0"], rel=1e-12) and b["P0_max"] == a["P0_max"]
    assert b["required_C"] == pytest.approx(1.5 * a["required_C"], rel=1e-9)
    assert b["dynamic_rule"].startswith("f_w = 1.5 times (ISO 281 Table 3, deep-groove")
    md = (tmp_path / "b" / "report.md").read_text()
    assert "load factor f_w = 1.5 (P for the life)" in md


def test_single_bearing_at_a_joint(tmp_path, rotary):
    """One deep-groove bearing in the gear plane: it takes the whole mesh force
    W_t/cos 20° = 1064.178 N and the weight 19.62 N; f0 Fa/C0 = 0.0916 → e = 0.19 > Fa/Fr:
    P = Fr, L10 = (5000/1064.178)³ 10⁶ rev at 286.479 rev/h. Out of the gear plane the
    joint's tilting moment 1064.178 N x 0.04 m fails it: a radial bearing carries none."""
    mech, traj = rotary
    single = "single: {type: deep-groove, C: 5000, C0: 3000, f0: 14}"
    f = _mutated(tmp_path, PAIR, single)
    r = ok("report", f, traj, "--out", tmp_path / "a", "--no-plots")
    jb = json.loads((tmp_path / "a" / "report.json").read_text())["bearings"]["turn"]
    assert jb["arrangement"] == "single" and list(jb["bearings"]) == ["single"]
    b = jb["bearings"]["single"]
    assert b["radial"]["peak"] == pytest.approx(1064.178, rel=1e-6)
    assert b["axial"]["peak"] == pytest.approx(19.62, rel=1e-9)
    assert b["P_mean"] == pytest.approx(1064.178, rel=1e-6)
    assert b["L10h"] == pytest.approx((5000 / 1064.178) ** 3 * 1e6 / 286.479, rel=1e-4)
    assert b["s0"] == pytest.approx(3000 / 1064.178, rel=1e-6)
    assert jb["status"] == "pass" and "single" in r.stdout
    # at the joint frame's origin, 40 mm below the gear plane: fails on the moment
    off = tmp_path / "off.yaml"
    off.write_text(f.read_text().replace("bearing: {offset: -0.04, single", "bearing: {single"))
    r = run("report", off, traj, "--out", tmp_path / "b", "--no-plots")
    assert r.exit_code == 1, r.stdout
    jb = json.loads((tmp_path / "b" / "report.json").read_text())["bearings"]["turn"]
    assert jb["status"] == "fail" and jb["bearings"]["single"]["checks"]["moment"] is False
    assert jb["reasons"] == ["a single radial bearing carries no tilting moment; the joint's"
                             " peaks at 42.57 N m: give a moment bearing or a pair"]
    assert "turn: a single radial bearing carries no tilting moment" in " ".join(r.stdout.split())


@pytest.mark.parametrize("new, fragments", [
    ("single: {type: deep-groove, at: 0.01, C: 5000, C0: 3000}",
     ["joints.turn.bearing", "a single bearing sits at the bearing centre: place it with"
      " bearing.offset, not 'at'"]),
    ("single: {type: deep-groove, C: 5000, C0: 3000}, moment: {type: crossed-roller,"
     " pitch_diameter: 0.05, C: 9000, C0: 9000}",
     ["joints.turn.bearing", "give one arrangement: a moment bearing, a pair or a single"
      " bearing, not two"]),
    ("pair: [{type: deep-groove, C: 5000, C0: 3000, locating: true}, {type: deep-groove, at:"
     " 0.02, C: 5000, C0: 3000}]",
     ["joints.turn.bearing", "each bearing of a pair needs its axial position 'at' (m from the"
      " bearing centre); pair[0] has none"]),
    ("single: {type: deep-groove, C: 5000, C0: 3000, fw: 0.8}",
     ["joints.turn.bearing.single.fw", "greater than or equal to 1"]),
])
def test_bearing_arrangement_errors(tmp_path, rotary, new, fragments):
    bad = _mutated(tmp_path, PAIR, new)
    line = error_line(run("report", bad, rotary[1], "--out", tmp_path / "o", "--no-plots"))
    for f in fragments:
        assert f in line, line


def test_stale_results_are_refused(tmp_path, rotary):
    """`report --results DIR` refuses (exit 2, naming both files) a mechanism or trajectory
    that differs in any number from what DIR's summary.json records; formatting, comments
    and the description do not count; an older folder without fingerprint is reported on
    with a warning."""
    mech, traj = rotary
    ana = tmp_path / "ana"
    ok("analyze", mech, traj, "--out", ana, "--no-plots")
    fp = json.loads((ana / "summary.json").read_text())["fingerprint"]
    assert set(fp) == {"mechanism", "trajectory", "trajectory_file", "grmtool"}
    assert fp["trajectory_file"] == str(traj.resolve()) and fp["grmtool"] == grmtool.__version__
    assert fp["mechanism"].startswith("sha256:") and len(fp["mechanism"]) == 7 + 64
    # the same numbers written differently: accepted
    same = tmp_path / "same.yaml"
    same.write_text("# reformatted\n" + ROTARY.replace("mass: 2.0,", "mass: 2,   ")
                    .replace("a turntable on", "a rotary table on"))
    ok("report", same, "--results", ana, "--no-plots", "--out", tmp_path / "r1")
    # a mass ten times larger: refused, nothing written
    heavy = _mutated(tmp_path, "mass: 2.0,", "mass: 20.0,")
    line = error_line(run("report", heavy, "--results", ana, "--no-plots", "--out", tmp_path / "r2"))
    assert line == (f"error: {heavy}: differs from the mechanism the analysis in {ana} was"
                    f" computed from (a number or name is not what {ana}/summary.json"
                    " records): re-run grmtool analyze, or give the trajectory instead of"
                    " --results")
    assert not (tmp_path / "r2").exists()
    # the trajectory changed after the analysis: refused
    text = traj.read_text().splitlines()
    text[5] = text[5].replace("0.5", "0.6", 1)
    traj.write_text("\n".join(text) + "\n")
    line = error_line(run("report", mech, "--results", ana, "--no-plots", "--out", tmp_path / "r3"))
    assert line == (f"error: {traj.resolve()}: has changed since the analysis in {ana} was"
                    f" computed from it ({ana}/summary.json records another content): re-run"
                    " grmtool analyze, or give the trajectory instead of --results")
    # gone: reported on, with a warning that says it is not checked
    traj.unlink()
    ok("report", mech, "--results", ana, "--no-plots", "--out", tmp_path / "r4")
    d = json.loads((tmp_path / "r4" / "report.json").read_text())
    assert (f"the trajectory {traj.resolve()} the analysis in {ana} was computed from is gone:"
            " whether it changed is not checked") in d["warnings"]
    # an older folder (no fingerprint): a warning
    summary = json.loads((ana / "summary.json").read_text())
    del summary["fingerprint"]
    (ana / "summary.json").write_text(json.dumps(summary))
    ok("report", mech, "--results", ana, "--no-plots", "--out", tmp_path / "r5")
    d = json.loads((tmp_path / "r5" / "report.json").read_text())
    assert (f"{ana}/summary.json records no fingerprint of its inputs (written by an older"
            " grmtool): whether it was computed from this mechanism is not checked") in d["warnings"]


def test_report_with_trajectory_records_the_fingerprint(tmp_path, rotary):
    mech, traj = rotary
    out = tmp_path / "out"
    ok("report", mech, traj, "--out", out, "--no-plots")
    fp = json.loads((out / "summary.json").read_text())["fingerprint"]
    from grmtool.model.fingerprint import file_fingerprint, mechanism_fingerprint
    assert fp["trajectory"] == file_fingerprint(traj)
    from grmtool.schema import load_spec
    assert fp["mechanism"] == mechanism_fingerprint(load_spec(mech)[0])
    ok("report", mech, "--results", out, "--no-plots")


# ------------------------------------------------------------------ bad input: exit 2
def _mutated(tmp_path, old: str, new: str) -> Path:
    assert ROTARY.count(old) == 1, old
    p = tmp_path / "bad.yaml"
    p.write_text(ROTARY.replace(old, new))
    return p


BAD_SIZING = {
    # name: (old, new, expected fragments of the error line)
    "unknown-gear-key": ("face_width: 0.02", "face_widht: 0.02",
                         ["gears.g.face_widht", "unknown key"]),
    "material-needs-hardness": ("{preset: through-hardened, hardness: 300}",
                                "{preset: through-hardened}", ["gears.g.material", "hardness"]),
    "unknown-preset": ("preset: through-hardened", "preset: bronze", ["gears.g.material.preset"]),
    "two-locating": ("at: 0.02, C: 5000, C0: 3000, f0: 14}",
                     "at: 0.02, C: 5000, C0: 3000, f0: 14, locating: true}",
                     ["joints.turn.bearing", "exactly one bearing"]),
    "angle-out-of-range": ("{type: deep-groove, at: 0.02, C: 5000, C0: 3000, f0: 14}",
                           "{type: angular-contact, angle: 60, at: 0.02, C: 5000, C0: 3000}",
                           ["joints.turn.bearing.pair[1].angle", "20-45 degrees"]),
    "negative-limit": ("peak_torque: 25", "peak_torque: -25", ["actuators.M1.peak_torque"]),
    "quality-range": ("face_width: 0.02,", "face_width: 0.02, quality: 14,", ["gears.g.quality"]),
}


GEOMETRY = "that the pitch radius 0.02 m and 20 teeth give"
BAD_GEOMETRY = {
    # a given module or face width the geometry does not bear out: the whole message
    "module-in-mm": ("module: 0.002", "module: 2",
                     f"gears.g.module: 2 m differs from the 0.002 m {GEOMETRY} (factor 1000);"
                     " the module looks like it is in mm: lengths in this file are in m"
                     " (2 mm is 0.002 m)"),
    "module-off": ("module: 0.002", "module: 0.0022",
                   f"gears.g.module: 0.0022 m differs from the 0.002 m {GEOMETRY} (factor 1.1)"),
    "module-degrees": ("module: 0.002", "module: 0.1146",
                       f"gears.g.module: 0.1146 m differs from the 0.002 m {GEOMETRY} (factor"
                       " 57.3); a factor of 57.3 = 180/π: an angle in degrees read as radians"
                       " (check angle_unit and the dh angles) moves the contact point, and so"
                       " the pitch radius"),
    "geometry-in-mm": ("module: 0.002", "module: 0.000002",
                       f"gears.g.module: 2e-06 m differs from the 0.002 m {GEOMETRY} (factor"
                       " 0.001); the geometry (dh, contact) looks like it is in mm while the"
                       " module is in m"),
    "face-width-in-mm": ("face_width: 0.02", "face_width: 8",
                         "gears.g.face_width: 8 m is 4000 modules (0.002 m); a face width is at"
                         " most 50 modules (3-5 circular pitches, 9-16 modules, is usual); the"
                         " face width looks like it is in mm: lengths in this file are in m"
                         " (8 mm is 0.008 m)"),
    "face-width-too-wide": ("face_width: 0.02", "face_width: 0.2",
                            "gears.g.face_width: 0.2 m is 100 modules (0.002 m); a face width is"
                            " at most 50 modules (3-5 circular pitches, 9-16 modules, is usual)"),
}


@pytest.mark.parametrize("case", list(BAD_GEOMETRY))
def test_module_and_face_width_against_the_geometry(tmp_path, rotary, case):
    old, new, message = BAD_GEOMETRY[case]
    bad = _mutated(tmp_path, old, new)
    out = tmp_path / "out"
    line = error_line(run("report", bad, rotary[1], "--out", out, "--no-plots"))
    assert line == f"error: {bad}:19: {message}"
    assert not out.exists()


def test_module_within_a_few_percent_is_a_note(tmp_path, rotary):
    """2.5 % off: the report runs and notes it (the tooth checks use the module given)."""
    bad = _mutated(tmp_path, "module: 0.002", "module: 0.00205")
    out = tmp_path / "out"
    ok("report", bad, rotary[1], "--out", out, "--no-plots")
    d = json.loads((out / "report.json").read_text())
    assert any("differs by +2.5%" in w for w in d["gears"]["g"]["warnings"])


@pytest.mark.parametrize("case", list(BAD_SIZING))
def test_bad_sizing_keys(tmp_path, rotary, case):
    old, new, fragments = BAD_SIZING[case]
    bad = _mutated(tmp_path, old, new)
    out = tmp_path / "out"
    line = error_line(run("report", bad, rotary[1], "--out", out, "--no-plots"))
    assert line.startswith(f"error: {bad}:"), line
    for f in fragments:
        assert f in line, line
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_usage_errors(tmp_path, rotary):
    mech, traj = rotary
    ana = tmp_path / "ana"
    ok("analyze", mech, traj, "--out", ana, "--no-plots")
    assert "not both" in error_line(run("report", mech, traj, "--results", ana, "--out",
                                        tmp_path / "x"))
    assert "--results" in error_line(run("report", mech))
    assert "--out" in error_line(run("report", mech, traj))
    # an analysis folder without joints.csv (an older grmtool) or of another mechanism
    (ana / "joints.csv").unlink()
    line = error_line(run("report", mech, "--results", ana))
    assert "joints.csv" in line and "re-run grmtool analyze" in line
    other = tmp_path / "paper"
    lines = REACH.read_text().splitlines()
    (tmp_path / "r.csv").write_text("\n".join(lines[:50]) + "\n")
    ok("analyze", PAPER, tmp_path / "r.csv", "--out", other, "--no-plots")
    line = error_line(run("report", mech, "--results", other))
    assert line == (f"error: {mech}: differs from the mechanism the analysis in {other} was"
                    f" computed from (a number or name is not what {other}/summary.json"
                    " records): re-run grmtool analyze, or give the trajectory instead of"
                    " --results")
    # a folder of an older grmtool (no fingerprint): the tables' columns still say so
    summary = json.loads((other / "summary.json").read_text())
    del summary["fingerprint"]
    (other / "summary.json").write_text(json.dumps(summary))
    line = error_line(run("report", mech, "--results", other))
    assert "gears.csv" in line and "g.tangential" in line and "another mechanism" in line
    # not an analysis folder at all
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert "not a grmtool analysis folder" in error_line(run("report", mech, "--results", foreign))
    assert listing(foreign) == ["notes.txt"]
    # --out is checked before the analysis runs
    line = error_line(run("report", mech, traj, "--out", foreign))
    assert "not a grmtool result folder" in line
    assert listing(foreign) == ["notes.txt"]


def test_bad_trajectory_writes_nothing(tmp_path, rotary):
    mech, _ = rotary
    bad = tmp_path / "bad.csv"
    bad.write_text("t,turn\n0,0\n0.1,abc\n0.2,0\n0.3,0\n")
    out = tmp_path / "out"
    line = error_line(run("report", mech, bad, "--out", out))
    assert f"{bad}:3" in line and "turn" in line
    assert not out.exists()


def test_angle_unit_of_bearing_angles(tmp_path, rotary):
    """The contact angle follows the file's angle_unit: 0.5 rad = 28.6° is valid."""
    text = ROTARY.replace("angle_unit: deg", "angle_unit: rad").replace(
        "theta: -90", f"theta: {-math.pi / 2!r}").replace(
        "pressure_angle: 20", f"pressure_angle: {math.radians(20)!r}").replace(
        "{type: deep-groove, at: 0.02, C: 5000, C0: 3000, f0: 14}",
        "{type: angular-contact, angle: 0.5, at: 0.02, C: 5000, C0: 3000}")
    mech = tmp_path / "rad.yaml"
    mech.write_text(text)
    out = tmp_path / "out"
    ok("report", mech, rotary[1], "--out", out, "--no-plots")
    d = json.loads((out / "report.json").read_text())
    assert "28.65" in d["bearings"]["turn"]["bearings"]["2"]["dynamic_rule"]


def test_results_form_reads_parquet_tables(tmp_path, rotary):
    """An analysis folder written with --format parquet is read back the same way."""
    pytest.importorskip("pyarrow")
    mech, traj = rotary
    ana = tmp_path / "ana"
    ok("analyze", mech, traj, "--out", ana, "--no-plots", "--format", "parquet")
    assert "joints.parquet" in listing(ana)
    ok("report", mech, "--results", ana, "--no-plots")
    d = json.loads((ana / "report.json").read_text())
    assert d["gears"]["g"]["loads"]["tangential"]["peak"] == pytest.approx(1000.0, rel=1e-12)
    assert d["bearings"]["turn"]["bearings"]["1"]["L10h"] == pytest.approx(2.8964e6, rel=1e-4)


def test_parquet_trajectory(tmp_path, rotary):
    """A Parquet trajectory is analysed like the CSV one."""
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq
    mech, traj = rotary
    data = np.loadtxt(traj, delimiter=",", skiprows=1)
    pq.write_table(pa.table({k: data[:, i] for i, k in enumerate(["t", "turn", "turn_d", "turn_dd"])}),
                   tmp_path / "turn.parquet")
    out = tmp_path / "out"
    ok("report", mech, tmp_path / "turn.parquet", "--out", out, "--no-plots")
    d = json.loads((out / "report.json").read_text())
    assert d["motors"]["M1"]["torque"]["peak"] == pytest.approx(20.0, rel=1e-9)


def test_idler_is_flagged_as_reversed_bending():
    """planar-2dof-idler: the idler (40 teeth, in g_d2i as k and in g_if as j) has each
    tooth loaded on both flanks every revolution: reversed bending in both pairs."""
    import grmtool
    from grmtool.schema import load_spec
    from grmtool.sizing import build_report
    from grmtool.trajectory import read_trajectory_csv
    path = ROOT / "mechanisms" / "planar-2dof-idler.yaml"
    spec, lines = load_spec(path)
    mech = grmtool.compile_mechanism(spec, lines, str(path))
    traj = read_trajectory_csv(ROOT / "mechanisms" / "planar-2dof-idler-reach.csv",
                               mech.primary_joint_names)
    rep = build_report(grmtool.analyze(mech, traj))
    g = rep.data["gears"]
    assert g["g_d2i"]["settings"]["idler"]["value"] == [False, True]
    assert g["g_if"]["settings"]["idler"]["value"] == [True, False]
    assert g["g_d2i"]["loads"]["reversed_bending"]["k"] and g["g_if"]["loads"]["reversed_bending"]["j"]
    assert not g["g_p1u"]["settings"]["idler"]["value"][0]


#: columns that hold names, counts or words (no unit to carry)
TEXT_COLUMNS = {"pair", "kind", "teeth", "status", "joint", "bearing", "type", "actuator",
                "samples outside envelope"}


def test_every_table_header_carries_its_unit(tmp_path, rotary):
    """The report tables (report.md and the terminal): every quantity's header names its
    unit ([-] when it has none); the motor speed in rad/s and in rpm."""
    from rich.console import Console
    from grmtool.cli.report_render import report_tables
    from grmtool.sizing.report import tables
    mech, traj = rotary
    out = tmp_path / "out"
    ok("report", mech, traj, "--out", out, "--no-plots")
    d = json.loads((out / "report.json").read_text())
    for table in tables(d):
        for col in table["columns"]:
            assert col in TEXT_COLUMNS or (col.endswith("]") and " [" in col), col
    motors = next(t for t in tables(d) if t["key"] == "motors")
    row = dict(zip(motors["columns"], motors["rows"][0]))
    assert row["peak speed [rad/s]"] == "2 / 5"
    assert row["peak speed [rpm]"] == f"{2 * 30 / math.pi:.4g} / {5 * 30 / math.pi:.4g}"
    md = (out / "report.md").read_text()
    assert "| peak speed [rad/s] | peak speed [rpm] |" in md
    con = Console(width=300, record=True)
    report_tables(d, con)
    text = con.export_text()
    for h in ("peak speed [rad/s]", "peak speed [rpm]", "S_F [-]", "s0 / required [-]",
              "L10h / target [h]", "required b [mm]"):
        assert h in text, h


def test_analysis_terminal_tables_carry_units(tmp_path, rotary):
    from rich.console import Console
    from grmtool.cli.render import analysis_summary
    mech, traj = rotary
    ok("analyze", mech, traj, "--out", tmp_path / "a", "--no-plots")
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    con = Console(width=300, record=True)
    analysis_summary(summary, con)
    text = con.export_text()
    for h in ("peak torque [N m]", "peak speed [rad/s]", "peak speed [rpm]", "peak power [W]",
              "tangential [N]", "radial [N]", "axial [N]", "tilt [N m]"):
        assert h in text, h
    assert f"{summary['actuators']['M1.speed']['peak'] * 30 / math.pi:.4g}" in text
