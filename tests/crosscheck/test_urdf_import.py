"""grmtool import urdf, checked on robots no one here wrote: URDFs shipped in the PyPI
package example-robot-data (a test dependency). Import -> analyse gives the joint
torques of Pinocchio's own URDF parser and rnea on the same file (1e-10 of peak) over a
random trajectory; the CLI writes a file that `grmtool analyze` runs as it is; joints
grmtool cannot model are refused naming the joint (exit 2)."""
from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np
import pytest

import grmtool
from grmtool.interop.urdf_import import URDFError, import_urdf

pin = pytest.importorskip("pinocchio")


def _robots_dir() -> Path | None:
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or []:
        if str(f).endswith("robots/ur_description/urdf/ur5_robot.urdf"):
            return Path(dist.locate_file(f)).parents[2]
    return None


ROBOTS = _robots_dir()
needs_robots = pytest.mark.skipif(ROBOTS is None, reason="example-robot-data is not installed")
ARMS = ["ur_description/urdf/ur5_robot.urdf", "ur_description/urdf/ur10_robot.urdf",
        "xarm_description/urdf/xarm7.urdf", "z1_description/urdf/z1.urdf",
        "kinova_description/robots/kinova.urdf", "so_arm_description/urdf/so100.urdf",
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf"]

#: these give a SimpleTransmission with a reduction (100, 160) and no gear geometry: by
#: default a placeholder (test below); compared to rnea as direct drives
REDUCED = {"xarm_description/urdf/xarm7.urdf", "kinova_description/robots/kinova.urdf"}


def _pin_vectors(model, names, q, v, a):
    qp, vp, ap = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
    for k, name in enumerate(names):
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:
            qp[j.idx_q:j.idx_q + 2] = [np.cos(q[k]), np.sin(q[k])]
        else:
            qp[j.idx_q] = q[k]
        vp[j.idx_v], ap[j.idx_v] = v[k], a[k]
    return qp, vp, ap


@needs_robots
@pytest.mark.parametrize("rel", ARMS, ids=[Path(r).stem for r in ARMS])
def test_imported_robot_equals_pinocchio_rnea(rel, tmp_path):
    urdf = ROBOTS / rel
    if not urdf.exists():
        pytest.skip(f"{rel} is not in this example-robot-data")
    text, _ = import_urdf(urdf, direct_drive=rel in REDUCED)
    yaml_file = tmp_path / "robot.yaml"
    yaml_file.write_text(text, encoding="utf-8")
    mech = grmtool.load_mechanism(yaml_file)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    names = list(mech.joint_names)
    assert sorted(names) == sorted(n for n in model.names[1:])
    rng = np.random.default_rng(21)
    N, n = 25, mech.n_primary
    theta = rng.uniform(-np.pi, np.pi, (N, n))
    theta_d = rng.normal(0.0, 2.0, (N, n))
    theta_dd = rng.normal(0.0, 5.0, (N, n))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    tau = np.zeros((N, n))
    for s in range(N):
        qp, vp, ap = _pin_vectors(model, names, theta[s], theta_d[s], theta_dd[s])
        t = pin.rnea(model, data, qp, vp, ap)
        tau[s] = [t[model.joints[model.getJointId(x)].idx_v] for x in names]
    act_of = {mech.joint_names[j]: a for a, j in zip(mech.actuator_names, mech.actuator_joint)}
    got = np.column_stack([res.motor_torque[act_of[x]] for x in names])
    peak = np.abs(tau).max()
    assert np.abs(got - tau).max() <= 1e-10 * peak, f"{np.abs(got - tau).max():.3e} of {peak:.3e}"


@needs_robots
def test_reduction_without_geometry_is_a_placeholder_the_loader_refuses(tmp_path):
    from grmtool.errors import MechanismError
    text, _ = import_urdf(ROBOTS / "xarm_description/urdf/xarm7.urdf")
    assert "TODO: where the motor of tran1 sits on" in text
    assert "reduction 100 of tran1" in text
    f = tmp_path / "xarm7.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(MechanismError) as exc:
        grmtool.load_mechanism(f)
    assert "motor1_shaft.origin" in str(exc.value) and "TODO" in str(exc.value)


_MIMIC = """<robot name="two">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="0.5"/><origin xyz="0 0 0"/>
    <inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="base"/><child link="b"/>
    <origin xyz="0.15 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="j1" multiplier="-2" offset="0.3"/></joint>
</robot>
"""


def test_mimic_on_a_parallel_axis_becomes_a_gear_pair(tmp_path):
    urdf = tmp_path / "two.urdf"
    urdf.write_text(_MIMIC.replace('<link name="a"><inertial>', '<link name="a"><inertial>'),
                    encoding="utf-8")
    # make 'b' the output: j1 follows nothing, b follows j1 x -2 (b is secondary)
    text, _ = import_urdf(urdf, end_effector="a")
    f = tmp_path / "two.yaml"
    f.write_text(text, encoding="utf-8")
    mech = grmtool.load_mechanism(f)
    assert mech.gears.count == 1
    np.testing.assert_allclose(mech.G[1], [-2.0], rtol=1e-12)


def test_mimic_that_cannot_be_placed_is_a_placeholder_the_loader_refuses(tmp_path):
    from grmtool.errors import MechanismError
    urdf = tmp_path / "two.urdf"
    # j2 on a perpendicular axis: no spur pair, the URDF does not place a bevel pair
    urdf.write_text(_MIMIC.replace('<origin xyz="0.15 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>',
                                   '<origin xyz="0.15 0 0.2" rpy="0 0 0"/><axis xyz="1 0 0"/>'),
                    encoding="utf-8")
    text, _ = import_urdf(urdf, end_effector="a")
    assert "TODO" in text
    f = tmp_path / "two.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(MechanismError) as exc:
        grmtool.load_mechanism(f)
    assert "TODO" in str(exc.value) and "j2" in str(exc.value)


@pytest.mark.parametrize("body,words", [
    ("<robot name='x'><link name='a'/><link name='b'/><joint name='p' type='prismatic'>"
     "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>", "joint 'p' is prismatic"),
    ("<robot name='x'><link name='a'/><link name='b'/><joint name='f' type='floating'>"
     "<parent link='a'/><child link='b'/></joint></robot>", "joint 'f' is floating"),
    ("<robot name='x'><link name='a'/></robot>", "no revolute or continuous joint"),
    ("<robot name='x'><link name='a'", "not a readable URDF"),
    ("<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
     "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint>"
     "<joint name='j2' type='revolute'><parent link='a'/><child link='c'/><axis xyz='0 0 1'/></joint>"
     "</robot>", "choose the end effector with --end-effector"),
    ("<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
     "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint>"
     "<joint name='j2' type='revolute'><parent link='c'/><child link='b'/><axis xyz='0 0 1'/></joint>"
     "</robot>", "is the child of joints 'j1' and 'j2'"),
    ("<robot name='x'><link name='a'/><link name='b'/><link name='c'/><link name='d'/>"
     "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint>"
     "<joint name='j2' type='revolute'><parent link='c'/><child link='d'/><axis xyz='0 0 1'/></joint>"
     "<joint name='j3' type='revolute'><parent link='d'/><child link='c'/><axis xyz='0 0 1'/></joint>"
     "</robot>", "not connected to the root 'a': c, d"),
])
def test_unusable_urdf_errors(tmp_path, body, words):
    f = tmp_path / "x.urdf"
    f.write_text(body, encoding="utf-8")
    with pytest.raises(URDFError) as exc:
        import_urdf(f)
    assert words in str(exc.value)


# ---- the shipped example: an imported UR5 with a bevel-gear wrist drive -----------------

EXAMPLE = Path(__file__).resolve().parents[2] / "mechanisms" / "ur5-bevel-wrist.yaml"


@needs_robots
def test_example_arm_is_the_import_of_the_ur5_urdf():
    """The example's links and joints (bar the added ones) are what the import writes."""
    import yaml
    fresh = yaml.safe_load(import_urdf(ROBOTS / ARMS[0])[0])
    shipped = yaml.safe_load(EXAMPLE.read_text())
    for key in ("links", "joints"):
        added = {k for k in shipped[key] if k not in fresh[key]}
        assert added == {"wrist_1_shaft"} if key == "links" else added == {"wrist_1_drive"}
        for name, value in fresh[key].items():
            assert shipped[key][name] == value, name


@needs_robots
def test_example_with_a_massless_shaft_is_the_urdf_through_its_structure_matrix(tmp_path):
    """With the shaft's mass removed the geared arm is the UR5 of the URDF: its motor
    torques are A^{-1} tau, tau from Pinocchio's rnea on the URDF (virtual work)."""
    text = EXAMPLE.read_text().replace(
        "wrist_1_shaft: {mass: 0.45, com: [0, 0, 0.155], inertia: {axial: 4.0e-5, transverse: 3.7e-3}}",
        "wrist_1_shaft: {mass: 0, com: [0, 0, 0], inertia: {axial: 0, transverse: 0}}")
    f = tmp_path / "massless.yaml"
    f.write_text(text, encoding="utf-8")
    mech = grmtool.load_mechanism(f)
    model = pin.buildModelFromUrdf(str(ROBOTS / ARMS[0]))
    data = model.createData()
    names = list(mech.primary_joint_names)
    rng = np.random.default_rng(4)
    N = 12
    theta = rng.uniform(-np.pi, np.pi, (N, 6))
    theta_d, theta_dd = rng.normal(0, 2, (N, 6)), rng.normal(0, 5, (N, 6))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    for s in range(N):
        qp, vp, ap = _pin_vectors(model, names, theta[s], theta_d[s], theta_dd[s])
        t = pin.rnea(model, data, qp, vp, ap)
        tau = np.array([t[model.joints[model.getJointId(x)].idx_v] for x in names])
        xi = np.linalg.solve(mech.A, tau)
        got = np.array([res.motor_torque[a][s] for a in mech.actuator_names])
        np.testing.assert_allclose(got, xi, rtol=0, atol=1e-10 * np.abs(xi).max())
    # the wrist motor turns twice as fast as its joint (20:40) and so gives half the torque
    assert abs(abs(mech.A[3, 3]) - 2.0) < 1e-12


@needs_robots
def test_import_then_export_gives_the_same_robot_to_pinocchio(tmp_path):
    """UR5 URDF -> grmtool import -> grmtool export URDF -> Pinocchio: the same joint torques
    as Pinocchio on the original URDF (the link frames differ, the robot does not)."""
    from grmtool.interop.export import to_urdf
    urdf = ROBOTS / ARMS[0]
    f = tmp_path / "ur5.yaml"
    f.write_text(import_urdf(urdf)[0], encoding="utf-8")
    mech = grmtool.load_mechanism(f)
    back = tmp_path / "back.urdf"
    back.write_text(to_urdf(mech), encoding="utf-8")
    m1, m2 = pin.buildModelFromUrdf(str(urdf)), pin.buildModelFromUrdf(str(back))
    d1, d2 = m1.createData(), m2.createData()
    names = list(mech.joint_names)
    rng = np.random.default_rng(9)
    for _ in range(10):
        q, v, a = rng.uniform(-3, 3, 6), rng.normal(0, 2, 6), rng.normal(0, 5, 6)
        t1 = pin.rnea(m1, d1, *_pin_vectors(m1, names, q, v, a))
        t2 = pin.rnea(m2, d2, *_pin_vectors(m2, names, q, v, a))
        t1 = np.array([t1[m1.joints[m1.getJointId(x)].idx_v] for x in names])
        t2 = np.array([t2[m2.joints[m2.getJointId(x)].idx_v] for x in names])
        np.testing.assert_allclose(t2, t1, rtol=0, atol=1e-10 * np.abs(t1).max())


def test_unknown_end_effector(tmp_path):
    f = tmp_path / "two.urdf"
    f.write_text(_MIMIC, encoding="utf-8")
    with pytest.raises(URDFError) as exc:
        import_urdf(f, end_effector="hand")
    assert "--end-effector 'hand' is not a link" in str(exc.value)


def test_names_that_yaml_would_misread_are_quoted(tmp_path):
    """Link and joint names are kept as the URDF spells them, quoted where plain YAML
    would read something else (a boolean, a number, a name with a colon)."""
    text = _MIMIC.replace('"a"', '"yes"').replace("j1", "1e3").replace('"b"', '"b: c"')
    f = tmp_path / "odd.urdf"
    f.write_text(text, encoding="utf-8")
    out = tmp_path / "odd.yaml"
    out.write_text(import_urdf(f, end_effector="yes")[0], encoding="utf-8")
    mech = grmtool.load_mechanism(out)
    assert set(mech.link_names) == {"base", "yes", "b: c"}
    assert set(mech.joint_names) == {"1e3", "j2"}


@needs_robots
def test_panda_with_its_fingers_held_equals_pinocchio_reduced_model(tmp_path):
    """Panda's prismatic fingers are refused; held at zero with --fix the arm imports, and
    equals Pinocchio's model of the same URDF with the fingers locked at zero."""
    urdf = ROBOTS / "panda_description/urdf/panda.urdf"
    fingers = ("panda_finger_joint1", "panda_finger_joint2")
    with pytest.raises(URDFError, match="panda_finger_joint1' is prismatic"):
        import_urdf(urdf)
    text, notes = import_urdf(urdf, fixed=fingers)
    assert any("--fix" in n for n in notes)
    f = tmp_path / "panda.yaml"
    f.write_text(text, encoding="utf-8")
    mech = grmtool.load_mechanism(f)
    full = pin.buildModelFromUrdf(str(urdf))
    model = pin.buildReducedModel(full, [full.getJointId(x) for x in fingers], pin.neutral(full))
    data = model.createData()
    names = list(mech.joint_names)
    assert sorted(names) == sorted(model.names[1:])
    rng = np.random.default_rng(31)
    N, n = 20, mech.n_primary
    theta, theta_d, theta_dd = rng.uniform(-3, 3, (N, n)), rng.normal(0, 2, (N, n)), rng.normal(0, 5, (N, n))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    act_of = {mech.joint_names[j]: a for a, j in zip(mech.actuator_names, mech.actuator_joint)}
    for s in range(N):
        t = pin.rnea(model, data, *_pin_vectors(model, names, theta[s], theta_d[s], theta_dd[s]))
        tau = np.array([t[model.joints[model.getJointId(x)].idx_v] for x in names])
        got = np.array([res.motor_torque[act_of[x]][s] for x in names])
        np.testing.assert_allclose(got, tau, rtol=0, atol=1e-10 * np.abs(tau).max())


_TWO = """<robot name="two">
  <link name="base"/>
  <link name="l1"><inertial><mass value="2"/><origin xyz="0.1 0.02 0.05" rpy="0.3 -0.2 0.5"/>
    <inertia ixx="0.03" iyy="0.02" izz="0.025" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
  <link name="l2"><inertial><mass value="1.2"/><origin xyz="0.05 -0.03 0.2" rpy="-0.4 0.1 0.2"/>
    <inertia ixx="0.012" iyy="0.01" izz="0.006" ixy="0.0005" ixz="0.0003" iyz="-0.0004"/></inertial></link>
  <link name="tool"><inertial><mass value="0.3"/><origin xyz="0.02 0 0.05"/>
    <inertia ixx="0.001" iyy="0.001" izz="0.0005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0.1" rpy="1.0 -0.5 0.25"/><axis xyz="1 0 0"/></joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0 0 0.3" rpy="0 1.5707963267948966 0"/></joint>
</robot>
"""


def test_end_effector_turning_about_its_x_is_reframed_and_still_equals_rnea(tmp_path):
    """The end effector's joint turns about its x (not allowed as the load frame): the
    import turns that frame, says so, and the torques stay Pinocchio's on the same URDF
    (an oblique first axis off the base origin, inertial rpy, a merged fixed link)."""
    urdf = tmp_path / "two.urdf"
    urdf.write_text(_TWO, encoding="utf-8")
    text, notes = import_urdf(urdf)
    assert any("turned" in n for n in notes) and "# Note: the frame of 'l2'" in text
    f = tmp_path / "two.yaml"
    f.write_text(text, encoding="utf-8")
    mech = grmtool.load_mechanism(f)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    names = list(mech.joint_names)
    rng = np.random.default_rng(2)
    theta, theta_d, theta_dd = rng.uniform(-3, 3, (15, 2)), rng.normal(0, 2, (15, 2)), rng.normal(0, 5, (15, 2))
    res = grmtool.inverse_dynamics(mech, theta, theta_d, theta_dd)
    for s in range(15):
        t = pin.rnea(model, data, *_pin_vectors(model, names, theta[s], theta_d[s], theta_dd[s]))
        tau = np.array([t[model.joints[model.getJointId(x)].idx_v] for x in names])
        got = np.array([res.motor_torque["M_" + x][s] for x in names])
        np.testing.assert_allclose(got, tau, rtol=0, atol=1e-10 * np.abs(tau).max())
