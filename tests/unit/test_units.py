"""Numbers with units in a mechanism file (docs/formats.md, *Units*): unit strings and the
``units:`` block give the same compiled mechanism as the SI file; a unit of the wrong
dimension is refused naming the key and the dimension; pint stays off the start-up path
of files that use no units. The expected values are written out by hand (1 mm = 1e-3 m,
1 rpm = 2 pi / 60 rad/s, 1 kg cm^2 = 1e-4 kg m^2), not computed by the code under test."""
from __future__ import annotations

import json
import re
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.errors import MechanismError
from grmtool.schema import mechanism_json_schema

REPO = Path(__file__).resolve().parents[2]

SPUR_SI = """\
name: spur-1dof
angle_unit: deg
gravity: [0, -9.81, 0]
base: base
end_effector: arm
links:
  base:   {}
  arm:    {mass: 2.0, com: [-0.2, 0, 0], inertia: {xx: 1.5e-3, yy: 2.8e-2, zz: 2.8e-2}}
  pinion: {mass: 0.6, com: [0, 0, -0.05], inertia: {axial: 6.0e-5, transverse: 5.0e-4}}
joints:
  shoulder: {parent: base, child: arm,    dh: {a: 0.4,   alpha: 0, d: 0,     theta: 0}}
  motor:    {parent: base, child: pinion, dh: {a: 0.108, alpha: 0, d: -0.04, theta: -90}}
gears:
  g_pa: {links: [pinion, arm], teeth: [18, 90], carrier: base, contact: [0, -0.09, -0.04],
         pressure_angle: 20, module: 0.001, face_width: 0.008}
actuators:
  M1: {joint: motor, peak_torque: 2.5, max_speed: 314.1592653589793, max_power: 150}
"""

# the same mechanism, every dimensioned number written another way
SPUR_STRINGS = """\
name: spur-1dof
angle_unit: rad
gravity: ["0 m/s^2", "-9810 mm/s^2", 0]
base: base
end_effector: arm
links:
  base:   {}
  arm:    {mass: 2000 g, com: [-20 cm, 0, 0], inertia: {xx: 15 kg cm^2, yy: 280 kg cm^2, zz: 0.028}}
  pinion: {mass: 0.6 kg, com: [0, 0, -50 mm], inertia: {axial: 60000 g mm^2, transverse: 5.0e-4}}
joints:
  shoulder: {parent: base, child: arm,    dh: {a: 400 mm, alpha: 0 deg, d: 0, theta: 0}}
  motor:    {parent: base, child: pinion, dh: {a: 108 mm, alpha: 0, d: -4 cm, theta: -90 deg}}
gears:
  g_pa: {links: [pinion, arm], teeth: [18, 90], carrier: base, contact: [0, -90 mm, -40 mm],
         pressure_angle: 20 deg, module: 1 mm, face_width: 8 mm}
actuators:
  M1: {joint: motor, peak_torque: 2500 mN m, max_speed: 3000 rpm, max_power: 0.15 kW}
"""

# the same mechanism with a units block: bare lengths in mm, speeds in rpm, inertias in kg mm^2
SPUR_BLOCK = """\
name: spur-1dof
units: {length: mm, angle: deg, speed: rpm, inertia: kg mm^2, power: kW}
gravity: [0, -9.81, 0]
base: base
end_effector: arm
links:
  base:   {}
  arm:    {mass: 2.0, com: [-200, 0, 0], inertia: {xx: 1500, yy: 28000, zz: 0.028 kg m^2}}
  pinion: {mass: 0.6, com: [0, 0, -50], inertia: {axial: 60, transverse: 500}}
joints:
  shoulder: {parent: base, child: arm,    dh: {a: 400, alpha: 0, d: 0,   theta: 0}}
  motor:    {parent: base, child: pinion, dh: {a: 108, alpha: 0, d: -40, theta: -90}}
gears:
  g_pa: {links: [pinion, arm], teeth: [18, 90], carrier: base, contact: [0, -90, -40],
         pressure_angle: 20, module: 1, face_width: 8}
actuators:
  M1: {joint: motor, peak_torque: 2.5, max_speed: 3000, max_power: 0.15}
"""


def load(tmp_path, text, name="mech.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return grmtool.load_mechanism(path)


def load_file_spec(tmp_path, text, name="mech.yaml"):
    """The validated schema of the file (what the compiled sizing part is built from)."""
    from grmtool.schema import load_spec
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_spec(path)[0]


def _same(a: grmtool.Mechanism, b: grmtool.Mechanism):
    for attr in ("gravity", "mass", "com_in_link", "inertia_in_link", "theta_offset",
                 "rot_x_alpha", "p_in_child", "fixed_rot", "fixed_origin", "A"):
        np.testing.assert_allclose(getattr(a, attr), getattr(b, attr), rtol=1e-12, atol=1e-15,
                                   err_msg=attr)
    np.testing.assert_allclose(a.gears.radius_j, b.gears.radius_j, rtol=1e-12)
    np.testing.assert_allclose(a.gears.tan_pressure, b.gears.tan_pressure, rtol=1e-12)


@pytest.mark.parametrize("text", [SPUR_STRINGS, SPUR_BLOCK], ids=["unit-strings", "units-block"])
def test_units_give_the_si_mechanism(tmp_path, text):
    si = load(tmp_path, SPUR_SI, "si.yaml")
    other = load(tmp_path, text)
    _same(si, other)
    g, a = other.sizing.gear("g_pa"), other.sizing.actuator("M1")
    assert g.module == pytest.approx(1e-3, rel=1e-12)
    assert g.face_width == pytest.approx(8e-3, rel=1e-12)
    assert a.max_speed == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-12)
    assert a.peak_torque == pytest.approx(2.5, rel=1e-12)
    assert a.max_power == pytest.approx(150.0, rel=1e-12)


def test_angle_string_in_a_radian_file_is_radians(tmp_path):
    spec = load_file_spec(tmp_path, SPUR_STRINGS)
    assert spec.angle_unit == "rad"
    assert spec.gears["g_pa"].pressure_angle == pytest.approx(20 * math.pi / 180, rel=1e-12)
    assert spec.joints["motor"].dh.theta == pytest.approx(-math.pi / 2, rel=1e-12)


def test_units_angle_sets_the_angle_unit(tmp_path):
    text = SPUR_BLOCK.replace("angle: deg", "angle: rad").replace("theta: -90}", "theta: -1.5707963267948966}")
    text = text.replace("pressure_angle: 20,", "pressure_angle: 0.3490658503988659,")
    spec = load_file_spec(tmp_path, text)
    assert spec.angle_unit == "rad"
    _same(load(tmp_path, SPUR_SI, "si.yaml"), load(tmp_path, text))


def test_sizing_keys_with_units(tmp_path):
    text = SPUR_SI.replace("face_width: 0.008}", "face_width: 0.008,\n         material: {"
                           "bending_allowable: 450 MPa, elastic_modulus: 206 GPa, poisson: 0.3}}")
    text = text.replace("  motor:    {parent: base, child: pinion, dh: {a: 0.108, alpha: 0, d: -0.04, theta: -90}}",
                        "  motor:    {parent: base, child: pinion, dh: {a: 0.108, alpha: 0, d: -0.04, theta: -90},"
                        "\n            bearing: {life_hours: 2 years, moment: {type: crossed-roller,"
                        " pitch_diameter: 60 mm, C: 12 kN, C0: 15000}}}")
    part = load(tmp_path, text).sizing                  # what the report reads: SI
    m = part.gear("g_pa").material
    assert (m.bending_allowable, m.elastic_modulus) == (pytest.approx(450e6), pytest.approx(206e9))
    b = part.bearing("motor")
    assert b.life_hours == pytest.approx(2 * 365.25 * 24, rel=1e-9)
    assert (b.moment.pitch_diameter, b.moment.C, b.moment.C0) == (
        pytest.approx(0.06), pytest.approx(12e3), pytest.approx(15e3))


def _error(tmp_path, text) -> str:
    path = tmp_path / "mech.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MechanismError) as info:
        grmtool.load_mechanism(path)
    return str(info.value).replace(str(path), "mech.yaml")


@pytest.mark.parametrize("old, new, message", [
    ("pressure_angle: 20,", "pressure_angle: 20 kg,",
     "mech.yaml:15: gears.g_pa.pressure_angle: '20 kg' is a mass, but pressure_angle needs an"
     " angle (deg or rad)"),
    ("module: 0.001,", "module: 1 N,",
     "mech.yaml:15: gears.g_pa.module: '1 N' is a force, but module needs a length (m, or e.g."
     " mm, cm, in)"),
    ("max_speed: 314.1592653589793,", "max_speed: 50 Hz,",
     "mech.yaml:17: actuators.M1.max_speed: '50 Hz' is of dimension 1 / [time], but max_speed"
     " needs a speed (rad/s, or e.g. rpm, deg/s, rev/s) ('Hz' and '1/min' name no angle:"
     " write rpm, rev/s or rad/s)"),
    ("max_speed: 314.1592653589793,", "max_speed: 3000 rad,",
     "mech.yaml:17: actuators.M1.max_speed: '3000 rad' is an angle, but max_speed needs a"
     " speed (rad/s, or e.g. rpm, deg/s, rev/s)"),
    ("com: [-0.2, 0, 0]", "com: [-0.2 deg, 0, 0]",
     "mech.yaml:8: links.arm.com[0]: '-0.2 deg' is an angle, but com needs a length (m, or"
     " e.g. mm, cm, in)"),
    ("teeth: [18, 90]", "teeth: [18 mm, 90]",
     "mech.yaml:14: gears.g_pa.teeth[0]: Input should be a valid integer, got str '18 mm'"
     " (this key is a plain number; it takes no unit)"),
    ("mass: 2.0,", "mass: '2.0',",
     "mech.yaml:8: links.arm.mass: '2.0' is text: write the number unquoted, or with its"
     " unit; mass needs a mass (kg, or e.g. g, lb)"),
    ("mass: 2.0,", "mass: 2 kgs m,",
     "mech.yaml:8: links.arm.mass: cannot read '2 kgs m' as a number with a unit (e.g. '2 mm',"
     " '3000 rpm'); mass needs a mass (kg, or e.g. g, lb)"),
    ("angle_unit: deg", "angle_unit: deg\nunits: {speed: Hz}",
     "mech.yaml:3: units.speed: 'Hz' is of dimension 1 / [time], not a speed (rad/s, or e.g."
     " rpm, deg/s, rev/s)"),
    ("angle_unit: deg", "angle_unit: deg\nunits: {length: furlong_s}",
     "mech.yaml:3: units.length: 'furlong_s' is not a unit grmtool knows; length needs a"
     " length (m, or e.g. mm, cm, in)"),
])
def test_wrong_unit_is_refused(tmp_path, old, new, message):
    assert old in SPUR_SI
    assert _error(tmp_path, SPUR_SI.replace(old, new, 1)) == message


def test_wrong_unit_through_the_cli(tmp_path):
    path = tmp_path / "mech.yaml"
    path.write_text(SPUR_SI.replace("pressure_angle: 20,", "pressure_angle: 20 kg,"), encoding="utf-8")
    r = subprocess.run([sys.executable, "-c", "from grmtool.cli.app import main; main()",
                        "graph", str(path)], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 2
    assert r.stderr.strip() == (f"error: {path}:15: gears.g_pa.pressure_angle: '20 kg' is a"
                                " mass, but pressure_angle needs an angle (deg or rad)")


_PROBE = ("import sys, grmtool; grmtool.load_mechanism(sys.argv[1]);"
          " print('pint' in sys.modules)")


@pytest.mark.parametrize("text, imported", [(SPUR_SI, False), (SPUR_STRINGS, True),
                                            (SPUR_BLOCK, True)],
                         ids=["plain-file", "unit-strings", "units-block"])
def test_pint_is_imported_only_for_files_with_units(tmp_path, text, imported):
    path = tmp_path / "mech.yaml"
    path.write_text(text, encoding="utf-8")
    out = subprocess.run([sys.executable, "-c", _PROBE, str(path)], capture_output=True,
                         text=True, check=True, cwd=REPO).stdout.strip()
    assert out == str(imported)


def test_shipped_mechanisms_load_without_pint():
    # the files that write no unit (a units: block or "1.65 mm", as the tutorial's sized
    # file does, needs pint)
    def writes_units(path):
        text = "\n".join(line.split("#")[0] for line in path.read_text().splitlines())
        return bool(re.search(r"^units:|[:,\[]\s*-?\d[\d.eE+-]*\s+[A-Za-z]", text, re.M))
    files = [str(p) for p in sorted((REPO / "mechanisms").glob("*.yaml"))
             if "sweep" not in p.name and not writes_units(p)]
    assert len(files) >= 7      # all shipped files but tutorial-wrist-sized
    probe = ("import sys, grmtool\nfor f in sys.argv[1:]: grmtool.load_mechanism(f)\n"
             "print('pint' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe, *files], capture_output=True, text=True,
                         check=True, cwd=REPO).stdout.strip()
    assert out == "False"


def test_json_schema_names_each_dimension():
    schema = json.loads(mechanism_json_schema())
    defs = schema["$defs"]

    def dim(model, key):
        prop = defs[model]["properties"][key]
        prop = next((p for p in prop.get("anyOf", [prop]) if "x-dimension" in p), prop)
        prop = prop.get("items", prop)
        return prop.get("x-dimension"), prop.get("x-unit")

    assert dim("GearSpec", "module") == ("length", "m")
    assert dim("GearSpec", "contact") == ("length", "m")
    assert dim("GearSpec", "pressure_angle") == ("angle", "the file's angle_unit")
    assert dim("ActuatorSpec", "max_speed") == ("speed", "rad/s")
    assert dim("InertiaSpec", "axial") == ("inertia", "kg m^2")
    assert dim("MaterialSpec", "bending_allowable") == ("stress", "Pa")
    assert dim("LinkSpec", "mass") == ("mass", "kg")
    assert dim("GearSpec", "quality") == (None, None)
    assert "units" in schema["properties"]


@pytest.mark.parametrize("text, dim, angle_unit, expected", [
    ("2 mm", "length", "deg", 2e-3),
    ("3000 rpm", "speed", "deg", 100 * math.pi),
    ("20 deg", "angle", "deg", 20.0),
    ("20 deg", "angle", "rad", math.pi / 9),
    ("1.2 kg cm^2", "inertia", "deg", 1.2e-4),
    ("450 MPa", "stress", "deg", 450e6),
    ("0.15 kW", "power", "deg", 150.0),
    ("2.5 N*m", "torque", "deg", 2.5),
    ("1 day", "time", "deg", 24.0),
    ("10 rev/s", "speed", "deg", 20 * math.pi),
    ("3000 RPM", "speed", "deg", 100 * math.pi),
    ("360 deg/s", "speed", "deg", 2 * math.pi),
    ("-90°", "angle", "rad", -math.pi / 2),
])
def test_the_issue_examples_convert(text, dim, angle_unit, expected):
    from grmtool.schema.units import convert
    assert convert(text, dim, angle_unit) == pytest.approx(expected, rel=1e-12)


def test_pint_import_leaves_optional_packages_importable():
    probe = ("import sys, grmtool.schema.units as u; u.registry();"
             " print([m for m in u._PINT_OPTIONAL if sys.modules.get(m, 0) is None])")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True, cwd=REPO).stdout.strip()
    assert out == "[]"
