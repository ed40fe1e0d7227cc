# tutorial-wrist: a 2-dof bevel-gear differential wrist (docs/tutorial.md).
# Frame 0 (base = forearm): origin at the wrist centre W, x0 forward, y0 up, z0 = pitch axis.
name: tutorial-wrist
description: 2-dof bevel-gear differential wrist (pitch and roll), both motors on the base
angle_unit: deg                       # angles of this file (alpha, theta, pressure angle)
units: {length: mm, inertia: kg mm^2} # bare lengths in mm, inertias in kg mm^2
gravity: [0, -9.81, 0]                # in frame 0: y0 is up
base: base
end_effector: flange

# Mass properties about the centre of mass, in the link's own frame.
links:
  base:   {}
  yoke:   {mass: 0.30, com: [0, 0, 10], inertia: {xx: 400, yy: 300, zz: 400}}
  flange: {mass: 0.15, com: [0, 0, -30], inertia: {xx: 60, yy: 60, zz: 30}}
  # motor rotor + shaft + 24 t bevel; rotors outboard of the gears
  gA:     {mass: 0.20, com: [0, 0, 20], inertia: {axial: 40, transverse: 100}}
  gB:     {mass: 0.20, com: [0, 0, -20], inertia: {axial: 40, transverse: 100}}

# Primary joints: distal D-H, Rz(theta + q) Tz(d) Tx(a) Rx(alpha).
# Secondary joints: a constant D-H placement in the parent's frame; the link spins about z.
joints:
  pitch: {parent: base, child: yoke,   dh: {a: 0, alpha: -90, d: 0,   theta: 0}}
  roll:  {parent: yoke, child: flange, dh: {a: 0, alpha: 0,   d: 60,  theta: 0}}
  jA:    {parent: base, child: gA,     dh: {a: 0, alpha: 0,   d: 24,  theta: 0}}
  jB:    {parent: base, child: gB,     dh: {a: 0, alpha: 0,   d: -24, theta: 0}}

# Gear pairs [motor side, output side]; contact point in the carrier's frame (yoke:
# x1 = x0, y1 = -z0, z1 = y0) at zero joint angles.
gears:
  gAo: {links: [gA, flange], teeth: [24, 32], carrier: yoke, contact: [0, -24, 18], pressure_angle: 20}
  gBo: {links: [gB, flange], teeth: [24, 32], carrier: yoke, contact: [0, 24, 18],  pressure_angle: 20}

# A gripper on the tool flange, in the flange's frame.
payload: {mass: 0.5, com: [0, 0, 40], inertia: {xx: 300, yy: 300, zz: 150}}

actuators:
  MA: {joint: jA}
  MB: {joint: jB}
