"""Unit slips caught where they are made (issue 11, item 4): each case starts from a
shipped mechanism, makes the slip a designer makes (mm typed in a file in m, a radian
value in a file in degrees, a differential's contact points on one side) and checks the
exact message, which names the entries that cause it."""
from __future__ import annotations

from pathlib import Path

import pytest

import grmtool
from grmtool.errors import MechanismError

MECH = Path(__file__).resolve().parents[2] / "mechanisms"


def _text(name: str, *pairs: tuple[str, str]) -> str:
    text = (MECH / name).read_text(encoding="utf-8")
    for old, new in pairs:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def _load(tmp_path, text):
    path = tmp_path / "mech.yaml"
    path.write_text(text, encoding="utf-8")
    return grmtool.load_mechanism(path), path


def _error(tmp_path, text) -> str:
    path = tmp_path / "mech.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MechanismError) as info:
        grmtool.load_mechanism(path)
    return str(info.value).replace(str(path), "mech.yaml")


MM_IN_M = ("dh: {a: 0.4,   alpha: 0, d: 0,", "dh: {a: 60,   alpha: 0, d: 60,")
DIFF_SAME_SIDE = ("contact: [0, -0.018, 0.015]", "contact: [0, 0.018, 0.015]")
RAD_IN_DEG = ("j1: {parent: base,  child: roll1, dh: {a: 0, alpha: -90,",
              "j1: {parent: base,  child: roll1, dh: {a: 0, alpha: -1.5708,")


def test_mm_in_a_metre_file_names_the_dh_entries(tmp_path):
    # a: 60, d: 60 on spur-1dof's shoulder: an 85 m arm, which loaded silently before
    assert _error(tmp_path, _text("spur-1dof.yaml", MM_IN_M)) == (
        "mech.yaml:42: joints.shoulder.dh.a: the mechanism reaches 84.85 m from the base"
        " frame (link 'arm' at zero joint angles), more than a robot can (10 m):"
        " joints.shoulder.dh.a = 60 m, joints.shoulder.dh.d = 60 m put it there; lengths are"
        " in m: for mm write e.g. '60 mm' (or set units: {length: mm})")


def test_pitch_radius_of_metres_names_the_dh_entry(tmp_path):
    # paper-3dof's upper arm a: 5 (for 0.5): within reach, but g67 gets a 4.5 m pitch radius
    text = _text("paper-3dof.yaml", ("dh: {a: 0.50,", "dh: {a: 5,"))
    assert _error(tmp_path, text) == (
        "mech.yaml:61: gears.g67.teeth: the contact point gives pitch radii 4.54 m and 0.08 m,"
        " ratio 56.75, but the teeth 20:40 give 0.5 (tolerance 1%); move the contact point or"
        " fix the teeth; a pitch radius of 4.54 m: joints.shoulder.dh.a = 5 m put it there;"
        " lengths are in m: for mm write e.g. '5 mm' (or set units: {length: mm})")


def test_consistent_pitch_radius_of_metres_is_a_warning(tmp_path):
    text = _text("spur-1dof.yaml", ("dh: {a: 0.108, alpha: 0, d: -0.04", "dh: {a: 1.62, alpha: 0, d: -0.04"),
                 ("contact: [0, -0.09, -0.04]", "contact: [0, -1.35, -0.04]"))
    mech, _ = _load(tmp_path, text)
    assert mech.warnings == (
        "gear pair g_pa has a pitch radius of 1.35 m: joints.motor.dh.a = 1.62 m,"
        " gears.g_pa.contact[1] = -1.35 m put it there; lengths are in m: for mm write e.g."
        " '1.62 mm' (or set units: {length: mm})",)


def test_radian_alpha_in_a_degree_file_is_named(tmp_path):
    assert _error(tmp_path, _text("bendix-wrist.yaml", RAD_IN_DEG)) == (
        "mech.yaml:95: gears.g56.teeth: the contact point gives pitch radii 0.0177273 m and"
        " 0.0165 m, ratio 1.0744, but the teeth 60:22 give 2.7273 (tolerance 1%); move the"
        " contact point or fix the teeth; likely cause: joints.j1.dh.alpha = -1.5708 (-90"
        " degrees written in radians?) in a file whose angles are in degrees (angle_unit:"
        " deg); write -90, or '-1.5708 rad'")


def test_radian_value_that_loads_is_a_warning(tmp_path):
    text = _text("spur-1dof.yaml", ("dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0}",
                                    "dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0.7854}"))
    mech, _ = _load(tmp_path, text)
    assert mech.warnings == (
        "an angle may be in the wrong unit: joints.shoulder.dh.theta = 0.7854 (45 degrees"
        " written in radians?) in a file whose angles are in degrees (angle_unit: deg);"
        " write 45, or '0.7854 rad'",)


def test_degree_value_in_a_radian_file_is_a_warning(tmp_path):
    text = _text("spur-1dof.yaml", ("angle_unit: deg", "angle_unit: rad"),
                 ("theta: -90}", "theta: -1.5707963267948966}"),
                 ("pressure_angle: 20}", "pressure_angle: 0.3490658503988659}"),
                 ("dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0}", "dh: {a: 0.4,   alpha: 0, d: 0,     theta: 90}"))
    mech, _ = _load(tmp_path, text)
    assert mech.warnings == (
        "an angle may be in the wrong unit: joints.shoulder.dh.theta = 90 (90 degrees (1.5708"
        " rad)?) in a file whose angles are in radians (angle_unit: rad); write 1.5708, or"
        " '90 deg'",)


def test_differential_contacts_on_one_side_name_the_pairs(tmp_path):
    assert _error(tmp_path, _text("bendix-wrist.yaml", DIFF_SAME_SIDE)) == (
        "mech.yaml:104: actuators: the structure matrix is singular: no actuator drives"
        " primary joint(s) j2, j3 independently (a motion of them moves no motor); the rows"
        " of gear pairs g63, g83 are dependent: a contact point on the wrong side of its axes"
        " (both contact points of a differential on the same side) is the usual cause; check"
        " their contact points, else move or add an actuator")


def test_shipped_mechanisms_load_without_plausibility_warnings():
    for path in sorted(MECH.glob("*.yaml")):
        if "sweep" in path.name:
            continue
        mech = grmtool.load_mechanism(path)
        assert not [w for w in mech.warnings if "wrong unit" in w or "pitch radius of" in w], path
