"""The loader rules of design/model.md section 3: one failing input per rule.

Every case starts from the paper-3dof file of the spec (``mechfiles.PAPER_3DOF``), changes
one thing, and checks that :func:`grmtool.load_mechanism` raises
:class:`~grmtool.errors.MechanismError` naming the offending key (its exact dotted path),
its YAML line, and saying what is wrong. The end of the file checks the gear-ratio signs
and the topology that the geometry of paper-3dof gives, worked out by hand.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.errors import MechanismError
from mechfiles import PAPER_3DOF as P
from mechfiles import line_of, replace, write

REPO = Path(__file__).resolve().parents[2]


def fails(tmp_path, text: str, key: str | None, line: int | None, *message: str) -> MechanismError:
    """Load ``text``; assert a MechanismError at ``key`` / ``line`` whose message contains
    every string in ``message``. Returns the error."""
    path = write(tmp_path, text)
    with pytest.raises(MechanismError) as info:
        grmtool.load_mechanism(path)
    err = info.value
    assert type(err) is MechanismError
    assert err.file == str(path)
    assert (err.key, err.line) == (key, line), str(err)
    for part in message:
        assert part in err.message, f"{part!r} not in {err.message!r}"
    where = f"{path}:{line}: " if line else f"{path}: "
    assert str(err) == where + (f"{key}: " if key else "") + err.message
    return err


def load(tmp_path, text: str) -> grmtool.Mechanism:
    return grmtool.load_mechanism(write(tmp_path, text))


def mutate(*pairs: tuple[str, str]) -> str:
    text = P
    for old, new in pairs:
        text = replace(text, old, new)
    return text


G45 = "  g45: {links: [m4, m5], teeth: [20, 40], carrier: base, contact: [-0.0666667, 0, -0.05]}"

# Each case: (replacements, expected key, a fragment of the expected line in the mutated
# text, distinctive parts of the message).
CASES = [
    # ---- schema: keys, types, numbers
    pytest.param([("angle_unit: deg", "angle_units: deg")], "angle_units", "angle_units:",
                 ["unknown key 'angle_units' (did you mean 'angle_unit'?)"],
                 id="unknown-key-top-level"),
    pytest.param([("pressure_angle: 20}\n  g67", "pressure_angel: 20}\n  g67")],
                 "gears.g52.pressure_angel", "  g52:", ["unknown key 'pressure_angel'"],
                 id="unknown-key-nested"),
    pytest.param([("end_effector: hand              # the chain runs base -> ... -> hand\n", "")],
                 "end_effector", "name: paper-3dof", ["required key 'end_effector' is missing"],
                 id="missing-required-key-top-level"),
    pytest.param([("child: upper,  dh", "dh")], "joints.shoulder.child", "  shoulder:",
                 ["required key 'child' is missing"], id="missing-required-key-nested"),
    pytest.param([("mass: 4.0", "mass: [4.0]")], "links.upper.mass", "  upper:",
                 ["valid number", "got list [4.0]"], id="wrong-type"),
    pytest.param([("teeth: [20, 80]", "teeth: [20.5, 80]")], "gears.g41.teeth[0]", "  g41:",
                 ["valid integer", "20.5"], id="wrong-type-list-item"),
    pytest.param([("angle_unit: deg", "angle_unit: degrees")], "angle_unit", "angle_unit:",
                 ["'deg' or 'rad'"], id="wrong-value-angle-unit"),
    pytest.param([("alpha: 0,  d: 0,     theta: 0}}\n  elbow", "alpha: 20 kg,  d: 0, theta: 0}}\n  elbow")],
                 "joints.shoulder.dh.alpha", "  shoulder:",
                 ["'20 kg' is a mass, but alpha needs an angle (deg or rad)"],
                 id="number-with-wrong-unit"),
    pytest.param([("mass: 4.0", "mass: .nan")], "links.upper.mass", "  upper:",
                 ["finite number", "NaN"], id="nan"),
    pytest.param([("d: 0.40", "d: -.inf")], "joints.waist.dh.d", "  waist:",
                 ["finite number", "infinity"], id="infinity"),
    pytest.param([("contact: [-0.08, 0, -0.05]", "contact: [-0.08, .inf, -0.05]")],
                 "gears.g41.contact[1]", "  g41:", ["finite number"], id="infinity-in-vector"),
    pytest.param([("mass: 4.0", "mass: -4.0")], "links.upper.mass", "  upper:",
                 ["greater than or equal to 0", "-4.0"], id="negative-mass"),
    # ---- inertia tensors
    # The file has only the six independent components {xx, yy, zz, xy, xz, yz}, so a
    # tensor read from a file is symmetric by construction: the asymmetric spelling is an
    # unknown key.
    pytest.param([("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}",
                   "inertia: {xx: 0.004, yy: 0.09, zz: 0.09, xy: 0.001, yx: 0.002}")],
                 "links.upper.inertia.yx", "  upper:", ["unknown key 'yx'"],
                 id="inertia-non-symmetric"),
    pytest.param([("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}",
                   "inertia: {xx: 0.004, yy: 0.09, zz: 0.09, xy: 0.05}")],
                 "links.upper.inertia", "  upper:", ["not positive semi-definite"],
                 id="inertia-not-psd"),
    pytest.param([("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}", "inertia: {xx: 0.004, yy: 0.02, zz: 0.09}")],
                 "links.upper.inertia", "  upper:",
                 ["0.004, 0.02, 0.09", "triangle inequality"], id="inertia-triangle-inequality"),
    pytest.param([("inertia: {axial: 1.5e-3, transverse: 1.0e-3}",
                   "inertia: {axial: 1.5e-3, transverse: 1.0e-3, zz: 1.5e-3}")],
                 "links.m5.inertia", "  m5:", ["either {axial, transverse}", "not both"],
                 id="inertia-both-forms"),
    pytest.param([("inertia: {axial: 1.5e-3, transverse: 1.0e-3}",
                   "inertia: {axial: 1.5e-3, transverse: 1.0e-3, xy: 1.0e-6}")],
                 "links.m5.inertia", "  m5:", ["not both"], id="inertia-both-forms-product"),
    pytest.param([("inertia: {xx: 0.004, yy: 0.09, zz: 0.09}", "inertia: {xx: 0.004, yy: 0.09}")],
                 "links.upper.inertia", "  upper:", ["needs xx, yy and zz"],
                 id="inertia-incomplete"),
    # ---- links and the joint tree
    pytest.param([("base: base ", "base: ground ")], "base", "base: ground",
                 ["'ground' is not a link", "links are: base, column"], id="base-not-a-link"),
    pytest.param([("end_effector: hand ", "end_effector: gripper ")], "end_effector",
                 "end_effector:", ["'gripper' is not a link"], id="end-effector-not-a-link"),
    pytest.param([("end_effector: hand ", "end_effector: base ")], "end_effector",
                 "end_effector:", ["must be a moving link"], id="end-effector-is-base"),
    pytest.param([("parent: column, child: upper", "parent: colum,  child: upper")],
                 "joints.shoulder.parent", "  shoulder:", ["'colum' is not a link"],
                 id="joint-parent-not-a-link"),
    pytest.param([("child: hand,", "child: hnd,")], "joints.elbow.child", "  elbow:",
                 ["'hnd' is not a link"], id="joint-child-not-a-link"),
    pytest.param([("parent: upper,  child: hand", "parent: hand,   child: hand")],
                 "joints.elbow.child", "  elbow:", ["cannot join a link to itself"],
                 id="joint-to-itself"),
    pytest.param([("parent: base,   child: m5,", "parent: m5,     child: base,")],
                 "joints.j5.child", "  j5:", ["the base 'base' is fixed"], id="base-as-child"),
    pytest.param([("child: m5, ", "child: m4, ")], "joints.j5.child", "  j5:",
                 ["link 'm4' is already the child of joint 'j4'", "one parent joint"],
                 id="link-with-two-parent-joints"),
    pytest.param([("parent: column, child: upper", "parent: hand,   child: upper")],
                 "joints.shoulder", "  shoulder:", ["cycle (upper -> hand -> upper)", "tree"],
                 id="cycle-of-joints"),
    pytest.param([("  shaft7: {mass: 0.5", "  spare: {}\n  shaft7: {mass: 0.5")],
                 "links.spare", "  spare:", ["'spare' is joined to nothing"],
                 id="unreachable-link"),
    pytest.param([("parent: upper,  child: shaft7", "parent: m6,     child: shaft7")],
                 "joints.j7.parent", "  j7:", ["'shaft7' is carried by secondary link 'm6'",
                                               "base -> column -> upper -> hand"],
                 id="secondary-on-secondary"),
    # ---- secondary links are axisymmetric
    pytest.param([("mass: 0.9, com: [0, 0, 0]", "mass: 0.9, com: [0.01, 0, 0]")],
                 "links.m6.com", "  m6:", ["'m6' must have its centre of mass on its axis"],
                 id="secondary-com-off-axis"),
    pytest.param([("inertia: {axial: 5.0e-4, transverse: 4.0e-4}",
                   "inertia: {xx: 4.0e-4, yy: 4.1e-4, zz: 5.0e-4}")],
                 "links.m6.inertia", "  m6:", ["'m6' must be axisymmetric", "xx = yy"],
                 id="secondary-not-axisymmetric"),
    pytest.param([("inertia: {axial: 5.0e-4, transverse: 4.0e-4}",
                   "inertia: {xx: 4.0e-4, yy: 4.0e-4, zz: 5.0e-4, xz: 1.0e-5}")],
                 "links.m6.inertia", "  m6:", ["'m6' must be axisymmetric"],
                 id="secondary-product-of-inertia"),
    # ---- gear pairs
    pytest.param([("links: [m5, upper]", "links: [m5, uppr]")], "gears.g52.links[1]", "  g52:",
                 ["'uppr' is not a link"], id="gear-unknown-link"),
    pytest.param([("carrier: column,", "carrier: colmn,")], "gears.g52.carrier", "  g52:",
                 ["'colmn' is not a link"], id="gear-unknown-carrier"),
    pytest.param([("carrier: base,   contact", "carrier: m4,     contact")],
                 "gears.g41.carrier", "  g41:", ["the carrier 'm4' is the gear's own link"],
                 id="gear-carrier-is-gear"),
    # m4 turns on the base; seen from the upper arm its axis moves with the shoulder joint
    pytest.param([("carrier: base,   contact", "carrier: upper,  contact")],
                 "gears.g41.carrier", "  g41:",
                 ["'m4' is not fixed in the carrier 'upper'", "joint 'shoulder'",
                  "coaxial condition"], id="gear-coaxial-condition"),
    # shaft7's axis lifted 0.01 m along z of the upper arm's frame: it misses m6's axis
    pytest.param([("child: shaft7, dh: {a: 0, ", "child: shaft7, dh: {a: 0.01,")],
                 "gears.g67.links", "  g67:", ["skew", "miss each other by 0.01 m"],
                 id="gear-skew-axes"),
    pytest.param([("contact: [-0.08, 0, -0.05]", "contact: [-0.10, 0, -0.05]")],
                 "gears.g41.contact", "  g41:", ["on the axis of the first gear"],
                 id="gear-contact-on-axis"),
    pytest.param([("contact: [-0.08, 0, -0.05]", "contact: [-0.08, 0.01, -0.05]")],
                 "gears.g41.contact", "  g41:", ["0.01 m out of the plane of the two gear axes"],
                 id="gear-contact-out-of-plane"),
    pytest.param([("teeth: [20, 80]", "teeth: [25, 75]")], "gears.g41.teeth", "  g41:",
                 ["ratio 0.25", "teeth 25:75 give 0.33333", "tolerance 1%"],
                 id="gear-teeth-radius-mismatch"),
    # 0.14 mm along the line of centres (ratio 0.9 % off) and 0.19 mm out of the plane
    # (0.95 % of the pitch radius): each within tolerance, together 0.236 mm > 1 % of 20 mm
    pytest.param([("contact: [-0.08, 0, -0.05]", "contact: [-0.07986, 0.00019, -0.05]")],
                 "gears.g41.contact", "  g41:",
                 ["0.000236 m from the exact pitch point [-0.08, 0, -0.05]", "more than 1%"],
                 id="gear-contact-off-pitch-point"),
    # the contact beyond the column's axis makes m4 (20 teeth) the ring around the column (80)
    pytest.param([("contact: [-0.08, 0, -0.05]", "contact: [0.0333333, 0, -0.05]")],
                 "gears.g41.contact", "  g41:",
                 ["first gear the ring of an internal pair", "fewer teeth (20 <= 80)"],
                 id="gear-ring-with-fewer-teeth"),
    pytest.param([("pressure_angle: 20}\n  g52", "pressure_angle: 50}\n  g52")],
                 "gears.g41.pressure_angle", "  g41:", ["between 0 and 45 degrees"],
                 id="gear-pressure-angle"),
    # ---- actuators and the structure matrix
    pytest.param([("  M3: {joint: j6}\n", "")], "actuators", "actuators:",
                 ["2 actuators for 3 primary joints (waist, shoulder, elbow)"],
                 id="too-few-actuators"),
    pytest.param([("  M3: {joint: j6}\n", "  M3: {joint: j6}\n  M4: {joint: j7}\n")],
                 "actuators", "actuators:", ["4 actuators for 3 primary joints"],
                 id="too-many-actuators"),
    pytest.param([("M3: {joint: j6}", "M3: {joint: j5}")], "actuators.M3.joint", "  M3:",
                 ["joint 'j5' is already driven by actuator 'M2'"], id="two-actuators-one-joint"),
    pytest.param([("M3: {joint: j6}", "M3: {joint: j66}")], "actuators.M3.joint", "  M3:",
                 ["'j66' is not a joint", "joints are: waist"], id="actuator-unknown-joint"),
    # M1 (via g41) and M2 (direct) both turn only the waist, M3 on shaft7 only the elbow
    pytest.param([("M2: {joint: j5}", "M2: {joint: waist}"), ("M3: {joint: j6}", "M3: {joint: j7}")],
                 "actuators", "actuators:",
                 ["structure matrix is singular", "primary joint(s) shoulder independently"],
                 id="singular-structure-matrix"),
    pytest.param([("  g73: {links", "  #g73: {links")], "gears", "gears:",
                 ["3 gear pairs for 4 secondary links", "fewer"], id="gear-pairs-vs-secondary-links"),
    # an extra (valid, external 20:40) mesh between the two motor gears on the base
    pytest.param([("  g73: {links", G45 + "\n  g73: {links")], "gears", "gears:",
                 ["5 gear pairs for 4 secondary links", "more"], id="more-gear-pairs-than-secondary-links"),
    # g73 replaced by g45: four pairs, but nothing fixes shaft7 (and so m6) any more
    pytest.param([("  g73: {links: [shaft7, hand], teeth: [20, 40], carrier: upper, contact: [-0.05, 0, -0.025], pressure_angle: 20}", G45)],
                 "gears", "gears:", ["do not determine the rotation", "m6, shaft7"],
                 id="gear-pairs-leave-secondary-links-free"),
    # ---- friction (docs/theory.md section 10)
    pytest.param([("contact: [-0.05, 0, -0.025], pressure_angle: 20}",
                   "contact: [-0.05, 0, -0.025], pressure_angle: 20, friction: {mu: 0.05},"
                   " efficiency: 0.98}")],
                 "gears.g73", "  g73:", ["either friction: {mu: ...} or efficiency"],
                 id="gear-friction-and-efficiency"),
    pytest.param([("contact: [-0.05, 0, -0.025], pressure_angle: 20}",
                   "contact: [-0.05, 0, -0.025], pressure_angle: 20, efficiency: 1.2}")],
                 "gears.g73.efficiency", "  g73:", ["less than or equal to 1"],
                 id="gear-efficiency-above-one"),
    # ---- joints placed by origin and axis (docs/formats.md, "Joint frames")
    pytest.param([("  waist:    {parent: base,   child: column, dh: {a: 0,     alpha: 90, d: 0.40,  theta: 0}}", "  waist:    {parent: base, child: column, dh: {d: 0.4}, axis: [0, 0, 1]}")],
                 "joints.waist", "  waist:", ["either by dh or by origin and axis"],
                 id="joint-dh-and-axis"),
    pytest.param([("  waist:    {parent: base,   child: column, dh: {a: 0,     alpha: 90, d: 0.40,  theta: 0}}", "  waist:    {parent: base, child: column, origin: {xyz: [0, 0, 0.4]}}")],
                 "joints.waist", "  waist:", ["needs its axis"], id="joint-origin-without-axis"),
    pytest.param([("  waist:    {parent: base,   child: column, dh: {a: 0,     alpha: 90, d: 0.40,  theta: 0}}", "  waist:    {parent: base, child: column, origin: {xyz: [0, 0, 0.4]}, axis: [0, 0, 0]}")],
                 "joints.waist", "  waist:", ["non-zero direction"], id="joint-zero-axis"),
    pytest.param([("  elbow:    {parent: upper,  child: hand,   dh: {a: 0,     alpha: 90, d: 0,     theta: 0}}", "  elbow:    {parent: upper,  child: hand, origin: {rpy: [90, 0, 0]}, axis: [1, 0, 0]}")],
                 "joints.elbow.axis", "  elbow:", ["x axis perpendicular to its joint's axis"],
                 id="end-effector-x-along-axis"),
]


@pytest.mark.parametrize("pairs, key, at, message", CASES)
def test_loader_rule(tmp_path, pairs, key, at, message):
    text = mutate(*pairs)
    fails(tmp_path, text, key, line_of(text, at), *message)


# ---------------------------------------------------------------- YAML level
def test_duplicate_key(tmp_path):
    text = mutate(("  M3: {joint: j6}\n", "  M3: {joint: j6}\n  M2: {joint: j6}\n"))
    fails(tmp_path, text, "actuators.M2", line_of(text, "  M2:", nth=1),
          f"duplicate key 'M2' (first at line {line_of(text, '  M2:', nth=0)})")


def test_duplicate_key_in_flow_mapping(tmp_path):
    text = mutate(("mass: 4.0,", "mass: 4.0, mass: 5.0,"))
    fails(tmp_path, text, "links.upper.mass", line_of(text, "  upper:"), "duplicate key 'mass'")


def test_merge_key_override_is_not_a_duplicate(tmp_path):
    """YAML merge keys: a key written out overrides a merged one; that is no duplicate."""
    text = mutate(("  m4:     {mass: 0.8,", "  m4:     &gear {mass: 0.8,"),
                  ("  m6:     {mass: 0.9, com: [0, 0, 0],     inertia: {axial: 5.0e-4, transverse: 4.0e-4}}",
                   "  m6:     {<<: *gear, mass: 0.9}"))
    mech = load(tmp_path, text)
    m6 = mech.link_index("m6")
    assert mech.mass[m6] == 0.9
    assert np.allclose(np.diag(mech.inertia_in_link[m6]), [4.0e-4, 4.0e-4, 2.0e-4])
    # a merged key that breaks a rule is reported at the merged key's own line
    bad = replace(text, "&gear {mass: 0.8, com: [0, 0, 0]", "&gear {mass: 0.8, com: [0, 0.1, 0]")
    fails(tmp_path, bad, "links.m4.com", line_of(bad, "  m4:"), "centre of mass on its axis")


def test_malformed_yaml(tmp_path):
    text = mutate(("gravity: [0, 0, -9.81]", "gravity: [0, 0, -9.81"))
    # PyYAML notices the unclosed bracket on the next line; the message names the first
    fails(tmp_path, text, None, line_of(text, "base: base"), "not valid YAML",
          "flow sequence (line 4)", "expected ',' or ']'")


def test_tab_indentation_is_malformed(tmp_path):
    text = mutate(("  M3: {joint: j6}", "\tM3: {joint: j6}"))
    fails(tmp_path, text, None, line_of(text, "M3:"), "not valid YAML")


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n", "---\n"])
def test_empty_file(tmp_path, text):
    fails(tmp_path, text, None, None, "empty")


def test_not_a_mapping(tmp_path):
    fails(tmp_path, "- base\n- hand\n", None, 1, "a mechanism file is a mapping")


def test_alias_bomb_fails_fast(tmp_path):
    rows = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for prev, name in zip("abcdefgh", "bcdefghi"):
        rows.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    text = "\n".join(rows) + "\n"            # 9**9 ~ 387 million strings when expanded
    start = time.perf_counter()
    fails(tmp_path, text, None, 1, "expands to more than", "write the mechanism out plainly")
    assert time.perf_counter() - start < 2.0


def test_merge_key_bomb_fails_fast(tmp_path):
    rows = ["l0: &l0 {" + ", ".join(f"k{i}: 1" for i in range(9)) + "}"]
    for i in range(1, 9):
        rows.append(f"l{i}: &l{i} {{<<: [" + ", ".join([f"*l{i - 1}"] * 9) + "]}")
    start = time.perf_counter()
    fails(tmp_path, "\n".join(rows) + "\n", None, 1, "expands to more than")
    assert time.perf_counter() - start < 2.0


def test_recursive_alias(tmp_path):
    fails(tmp_path, "name: x\nlinks: &l {base: *l}\n", "links.base", 2, "recursive")


def test_deep_nesting(tmp_path):
    text = "name: " + "[" * 80 + "]" * 80 + "\n"
    # the 64th level is the 63rd list inside 'name'
    fails(tmp_path, text, "name" + "[0]" * 63, 1, "nested more than 64 levels")


def test_exponent_without_dot_is_a_number(tmp_path):
    """YAML 1.1 reads ``2e-4`` as a string; the loader reads it as the number it is."""
    mech = load(tmp_path, mutate(("{axial: 2.0e-4, transverse: 4.0e-4}", "{axial: 2e-4, transverse: 4E-4}")))
    m4 = mech.link_index("m4")
    assert np.allclose(np.diag(mech.inertia_in_link[m4]), [4.0e-4, 4.0e-4, 2.0e-4])


# ---------------------------------------------------------------- valid corner cases
def test_serial_robot_without_gears_is_valid(tmp_path):
    """No secondary links, no gears, every primary joint driven directly: A = I."""
    text = """\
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
    mech = load(tmp_path, text)
    assert mech.gears.count == 0
    assert np.array_equal(mech.A, np.eye(2))
    mech2 = load(tmp_path, text.replace("actuators:", "gears: {}\nactuators:"))
    assert np.array_equal(mech2.A, np.eye(2))


def test_shipped_file_matches_spec_example(tmp_path):
    shipped = grmtool.load_mechanism(REPO / "mechanisms" / "paper-3dof.yaml")
    spec = load(tmp_path, P)
    assert shipped.link_names == spec.link_names
    assert np.array_equal(shipped.A, spec.A)
    assert np.array_equal(shipped.gears.ratio, spec.gears.ratio)
    assert np.array_equal(shipped.inertia_in_link, spec.inertia_in_link)


# ---------------------------------------------------------------- ratio signs
def ratios(mech) -> dict[str, float]:
    return dict(zip(mech.gears.names, mech.gears.ratio))


def test_paper_3dof_gear_ratios(tmp_path):
    """Pitch radii and signed ratios of paper-3dof, from the geometry (see
    :func:`test_paper_3dof_structure_matrix` for the derivation)."""
    mech = load(tmp_path, P)
    g = mech.gears
    assert g.kind == ("external", "bevel", "bevel", "bevel")
    assert np.allclose(g.radius_j, [0.02, 0.06, 0.04, 0.025])
    assert np.allclose(g.radius_k, [0.08, 0.03, 0.08, 0.05])
    assert np.allclose(g.ratio, [-0.25, 2.0, 0.5, -0.5])
    assert np.allclose(g.contact_in_carrier, g.contact_typed, atol=1e-15)   # exact already


@pytest.mark.parametrize("joint, old, pair, expected", [
    # spur pair: m4's axis z4 turned to -z by alpha = 180
    ("j4", "a: -0.10, alpha: 0,", "g41", +0.25),
    # bevel pair: m5's axis z5 turned to -z (still coaxial with the waist)
    ("j5", "child: m5,     dh: {a: 0,     alpha: 0,", "g52", -2.0),
])
def test_reversed_secondary_axis_flips_ratio_sign(tmp_path, joint, old, pair, expected):
    base = ratios(load(tmp_path, P))
    flipped = load(tmp_path, mutate((old, old.replace("alpha: 0,", "alpha: 180,"))))
    assert base[pair] == pytest.approx(-expected)
    assert ratios(flipped)[pair] == pytest.approx(expected)
    for other in base:
        if other != pair:
            assert ratios(flipped)[other] == pytest.approx(base[other])


def test_reversed_axis_flips_structure_matrix_column(tmp_path):
    """q4 = theta_waist / e41: with z4 reversed, M1's column of A changes sign."""
    mech = load(tmp_path, mutate(("a: -0.10, alpha: 0,", "a: -0.10, alpha: 180,")))
    assert np.allclose(mech.A, [[4, 1, 0], [0, 0.5, 1], [0, 0, -4]])


def test_contact_on_the_far_side_makes_an_internal_pair_with_positive_ratio(tmp_path):
    """The contact point of g41 moved from between the axes (x = -0.08, external) to beyond
    m4's axis (x = -0.1 - 0.1/3): m4 (20 teeth, r = 0.1 * 20/60) rolls inside a ring on
    the column (80 teeth, r = 0.1 * 80/60), both turn the same way: e41 = +n4/n1 = +1/4."""
    mech = load(tmp_path, mutate(("contact: [-0.08, 0, -0.05]", "contact: [-0.1333333, 0, -0.05]")))
    g = mech.gears
    assert g.kind[0] == "internal"
    assert g.ratio[0] == pytest.approx(0.25)
    assert (g.radius_j[0], g.radius_k[0]) == pytest.approx((0.1 / 3, 0.4 / 3))
    assert g.side_s[0] == 1.0                      # j (m4) is the pinion, not the ring
    assert np.allclose(g.contact_in_carrier[0], [-0.1 - 0.1 / 3, 0, -0.05])
    assert mech.A[0, 0] == pytest.approx(4.0)


def test_internal_pair_with_ring_as_first_gear_has_positive_ratio(tmp_path):
    """Teeth swapped so m4 has 80 and the column 20 (kept on the same axes: D = 0.1), and
    the contact beyond the column's axis: m4 is now the ring (r = 0.1 * 80/60) around a
    column pinion (r = 0.1 * 20/60); same sense of rotation, e41 = +80/20 = +4."""
    mech = load(tmp_path, mutate(("teeth: [20, 80]", "teeth: [80, 20]"),
                                 ("contact: [-0.08, 0, -0.05]", "contact: [0.0333333, 0, -0.05]")))
    g = mech.gears
    assert g.kind[0] == "internal"
    assert g.side_s[0] == -1.0
    assert g.ratio[0] == pytest.approx(4.0)
    assert mech.A[0, 0] == pytest.approx(0.25)


# ---------------------------------------------------------------- topology
def test_paper_3dof_structure_matrix(tmp_path):
    """A = [[e14, 1, 0], [0, e25, 1], [0, 0, e37 e76]] = [[-4, 1, 0], [0, 0.5, 1], [0, 0, -4]].

    Reference pose (all joint variables 0), world = base frame 0:
    - waist: a=0, alpha=90, d=0.4 -> o1 = (0, 0, 0.4), x1 = (1,0,0), y1 = (0,0,1),
      z1 = (0,-1,0). shoulder: a=0.5 -> o2 = (0.5, 0, 0.4), frame 2 parallel to frame 1.
      elbow turns about z2 = (0,-1,0) through o2.
    - m4 turns about +z through (-0.1, 0, -0.05); m5 about +z through the origin (coaxial
      with the waist); m6 about z1 = (0,-1,0) through o1 + 0.08 y (coaxial with the
      shoulder); shaft7 (theta 90, alpha 90 from frame 2) about z7 = x2 = (1,0,0) through o2.
    - g41 (carrier base), contact (-0.08, 0, -0.05): 0.02 from m4's axis, 0.08 from the
      waist axis, between them: external, 0.02/0.08 = 20/80. Velocities at the contact:
      w4 z x (0.02 x) = 0.02 w4 y, w1 z x (-0.08 x) = -0.08 w1 y -> e41 = w1/w4 = -1/4.
    - g52 (carrier column), contact o1 + (-0.03) y1 + 0.06 z1 = (0, -0.06, 0.37); the axes
      meet at o1 (bevel); radii 0.06 (from z0) and 0.03 (from the shoulder axis), 40/20.
      m5: w z x (0, -0.06, 0) = 0.06 w x; upper: w (-y) x (0, 0, -0.03) = 0.03 w x ->
      e52 = +2.
    - g67 (carrier upper), contact o2 + (-0.46) x2 + (-0.08) z2 = (0.04, 0.08, 0.4); axes
      meet at o1; radii 0.04 (from the shoulder axis) and 0.08 (from shaft7's), 20/40.
      m6: w (-y) x (0.04 x) = 0.04 w z; shaft7: w x x (0.08 y) = 0.08 w z -> e67 = +1/2.
    - g73 (carrier upper), contact o2 + (-0.05) x2 + (-0.025) z2 = (0.45, 0.025, 0.4); axes
      meet at o2; radii 0.025 (shaft7) and 0.05 (elbow axis), 20/40.
      shaft7: w x x (0.025 y) = 0.025 w z; hand: w (-y) x (-0.05 x) = -0.05 w z ->
      e73 = -1/2.
    Each e is a rotation relative to the pair's carrier (q: secondary, theta: primary):
      theta_w = e41 q4;  theta_s = e52 (q5 - theta_w);  q7 = e67 (q6 - theta_s);
      theta_e = e73 q7.
    So q4 = e14 theta_w, q5 = theta_w + e25 theta_s, q6 = theta_s + e37 e76 theta_e with
    e14 = 1/e41 = -4, e25 = 1/e52 = 1/2, e37 e76 = 1/(e73 e67) = -4, and Q = A^T Theta.
    """
    mech = load(tmp_path, P)
    e = ratios(mech)
    e14, e25, e37, e76 = 1 / e["g41"], 1 / e["g52"], 1 / e["g73"], 1 / e["g67"]
    assert np.allclose(mech.A, [[e14, 1, 0], [0, e25, 1], [0, 0, e37 * e76]], atol=1e-12)
    assert np.allclose(mech.A, [[-4, 1, 0], [0, 0.5, 1], [0, 0, -4]], atol=1e-12)
    assert np.linalg.det(mech.A) == pytest.approx(8.0)
    # B: q = B theta for q4..q7 (the file's comment)
    assert np.allclose(mech.B, [[-4, 0, 0], [1, 0.5, 0], [0, 1, -4], [0, 0, -2]], atol=1e-12)


def test_paper_3dof_solve_order_and_pseudo_triangular(tmp_path):
    topo = load(tmp_path, P).topology
    assert topo.solve_order_text() == "(hand → shaft7 → m6), (upper → m5), (column → m4)"
    assert topo.pseudo_triangular is True


def test_paper_3dof_axis_labels(tmp_path):
    mech = load(tmp_path, P)
    label = dict(zip(mech.joint_names, mech.topology.axis_label))
    assert label["waist"] == label["j5"]
    assert label["shoulder"] == label["j6"]
    # every other pair differs: elbow, j4 and j7 have axes of their own
    assert len({label[j] for j in ("waist", "shoulder", "elbow", "j4", "j7")}) == 5
    assert mech.topology.role == ("base", "primary", "primary", "primary",
                                  "secondary", "secondary", "secondary", "secondary")


def test_expansion_is_counted_as_the_conversion_counts():
    """The alias check counts, without building them, exactly the values the conversion
    builds (merged sources, values, items): the same count on a document of shared
    anchors and merge keys, and a document at MAX_NODES loads while one more value fails."""
    from grmtool.schema import yamlio
    text = ("base: &b {x: 1, y: [1, 2, {z: 3}]}\n"
            "more: &m {<<: *b, w: [*b, *b]}\n"
            "top: {<<: [*m, *b], v: [*m, *m, 4]}\n")
    loader = yamlio._Loader(text)
    root = loader.get_single_node()
    budget = yamlio._Budget("t.yaml")
    yamlio._convert(root, loader, (), yamlio.LineMap(), budget)
    loader.dispose()
    assert yamlio._expanded_sizes(root)[id(root)] == budget.count
    # the root, a's list and its 1000 items, b's list: 1003 values; b holds the rest
    leaves = yamlio.MAX_NODES - 1003
    at_cap = "a: &a [" + ", ".join(["1"] * 1000) + "]\nb: [" + ", ".join(
        ["*a"] * (leaves // 1001)) + ", " + ", ".join(["1"] * (leaves % 1001)) + "]\n"
    data, _ = yamlio.load_yaml_text(at_cap)
    assert len(data["b"]) == leaves // 1001 + leaves % 1001 and len(data["b"][0]) == 1000
    with pytest.raises(MechanismError, match="expands to more than"):
        yamlio.load_yaml_text(at_cap.replace("b: [", "b: [0, ", 1))
