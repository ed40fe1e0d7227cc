# ur5-bevel-wrist: a UR5 whose first wrist joint is driven from the elbow through bevel gears.
#
# The arm is `grmtool import urdf ur5_robot.urdf` (the URDF of the PyPI package
# example-robot-data) as written by the import, unchanged; the gear train below the
# "added" lines is written on top of it. Worked example: docs/example-ur5-wrist.md.
#
# ur5: imported by `grmtool import urdf` from ur5_robot.urdf
# Joints keep URDF's frames: origin {xyz (m), rpy (rad)} places the child frame in the
# parent frame; the joint turns about axis (in the child frame). docs/formats.md, "Joint
# frames" and "URDF and MJCF", says what this means and what is not imported (geometry,
# limits, damping).
# Fixed joints merged into their parent link: ee_fixed_joint (ee_link into wrist_3_link), base_link-base_fixed_joint (base into world), wrist_3_link-tool0_fixed_joint (tool0 into wrist_3_link), world_joint (base_link into world).
name: ur5-bevel-wrist
description: "UR5 (imported from ur5_robot.urdf) with wrist_1 driven from the elbow through a shaft and a 20:40 bevel pair"
angle_unit: rad
gravity: [0, 0, -9.81]
base: world
end_effector: wrist_3_link        # the chain: world -> shoulder_link -> upper_arm_link -> forearm_link -> wrist_1_link -> wrist_2_link -> wrist_3_link

links:     # mass (kg), centre of mass (m), inertia about it (kg m^2), in the link's frame
  world: {mass: 4, com: [0, 0, 0],
    inertia: {xx: 0.00443333156, yy: 0.00443333156, zz: 0.0072, xy: 0, xz: 0, yz: 0}}   # with base_link, base
  shoulder_link: {mass: 3.7, com: [0, 0, 0],
    inertia: {xx: 0.010267495893, yy: 0.010267495893, zz: 0.00666, xy: 0, xz: 0, yz: 0}}
  upper_arm_link: {mass: 8.393, com: [0, 0, 0.28],
    inertia: {xx: 0.22689067591, yy: 0.22689067591, zz: 0.0151074, xy: 0, xz: 0, yz: 0}}
  forearm_link: {mass: 2.275, com: [0, 0, 0.25],
    inertia: {xx: 0.049443313555999985, yy: 0.049443313555999985, zz: 0.004095, xy: 0, xz: 0, yz: 0}}
  wrist_1_link: {mass: 1.219, com: [0, 0, 0],
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, xy: 0, xz: 0, yz: 0}}
  wrist_2_link: {mass: 1.219, com: [0, 0, 0],
    inertia: {xx: 0.111172755531, yy: 0.111172755531, zz: 0.21942, xy: 0, xz: 0, yz: 0}}
  wrist_3_link: {mass: 0.1879, com: [0, 0, 0],
    inertia: {xx: 0.0171364731454, yy: 0.0171364731454, zz: 0.033822, xy: 0, xz: 0, yz: 0}}   # with tool0, ee_link
  # added: the wrist_1 motor sits at the elbow end of the forearm; its rotor and a 0.31 m
  # shaft along the forearm (a tube, 0.45 kg) turn about the forearm's z axis and carry
  # the 20-tooth bevel pinion at the wrist end (centre of mass halfway along)
  wrist_1_shaft: {mass: 0.45, com: [0, 0, 0.155], inertia: {axial: 4.0e-5, transverse: 3.7e-3}}

joints:    # parent -> child; origin in the parent's frame, axis in the child's
  shoulder_pan_joint: {parent: world, child: shoulder_link,   # revolute
    origin: {xyz: [0, 0, 0.089159], rpy: [0, 0, 0]}, axis: [0, 0, 1]}
  shoulder_lift_joint: {parent: shoulder_link, child: upper_arm_link,   # revolute
    origin: {xyz: [0, 0.13585, 0], rpy: [0, 1.57079632679, 0]}, axis: [0, 1, 0]}
  elbow_joint: {parent: upper_arm_link, child: forearm_link,   # revolute
    origin: {xyz: [0, -0.1197, 0.425], rpy: [0, 0, 0]}, axis: [0, 1, 0]}
  wrist_1_joint: {parent: forearm_link, child: wrist_1_link,   # revolute
    origin: {xyz: [0, 0, 0.39225], rpy: [0, 1.57079632679, 0]}, axis: [0, 1, 0]}
  wrist_2_joint: {parent: wrist_1_link, child: wrist_2_link,   # revolute
    origin: {xyz: [0, 0.093, 0], rpy: [0, 0, 0]}, axis: [0, 0, 1]}
  wrist_3_joint: {parent: wrist_2_link, child: wrist_3_link,   # revolute
    origin: {xyz: [0, 0, 0.09465], rpy: [0, 0, 0]}, axis: [0, 1, 0]}
  # added: the shaft's bearing 0.05 m from the elbow joint along the forearm, on its axis
  wrist_1_drive: {parent: forearm_link, child: wrist_1_shaft,
    origin: {xyz: [0, 0, 0.05], rpy: [0, 0, 0]}, axis: [0, 0, 1],
    bearing: {offset: 0.155}}

# added: a straight bevel pair; the pinion's axis (forearm z, through the shaft) meets
# wrist_1's axis (forearm y at z = 0.39225) at the apex [0, 0, 0.39225]; pitch radii
# 12 mm (pinion, its distance from the shaft axis) and 24 mm (wheel, its distance from
# wrist_1's axis): the contact point, in the forearm's frame
gears:     # [actuator side, output side]; contact point in the carrier's frame
  wrist_1_bevel: {links: [wrist_1_shaft, wrist_1_link], teeth: [20, 40], carrier: forearm_link,
    contact: [0, 0.012, 0.36825], pressure_angle: 0.3490658503988659}   # 20 deg (the file is in rad)

actuators: # one motor per driven joint
  shoulder_pan_motor: {joint: shoulder_pan_joint}
  shoulder_lift_motor: {joint: shoulder_lift_joint}
  elbow_motor: {joint: elbow_joint}
  wrist_1_motor: {joint: wrist_1_drive}       # added: moved from wrist_1_joint to the shaft
  wrist_2_motor: {joint: wrist_2_joint}
  wrist_3_motor: {joint: wrist_3_joint}
