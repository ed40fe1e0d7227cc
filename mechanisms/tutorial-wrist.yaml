# tutorial-wrist: a 2-dof bevel-gear differential wrist (docs/tutorial.md).
# Frame 0 (base = forearm): origin at the wrist centre W, x0 forward, y0 up, z0 = pitch axis.
name: tutorial-wrist
description: 2-dof bevel-gear differential wrist (pitch and roll), both motors on the base
angle_unit: deg              # angles of this file (alpha, theta, pressure angle)
gravity: [0, -9.81, 0]       # in frame 0 (m/s^2): y0 is up
base: base
end_effector: flange

# Mass properties about the centre of mass, in the link's own frame.
links:
  base:   {}
  # the yoke's cable guide, on the gB side, puts its centre of mass 2 mm off the mid-plane
  yoke:   {mass: 0.30, com: [0, 0.002, 0.010], inertia: {xx: 4.0e-4, yy: 3.0e-4, zz: 4.0e-4}}
  flange: {mass: 0.15, com: [0, 0, -0.030], inertia: {xx: 6.0e-5, yy: 6.0e-5, zz: 3.0e-5}}
  # motor rotor + shaft + 24 t bevel; rotors outboard of the gears
  gA:     {mass: 0.20, com: [0, 0, 0.020],  inertia: {axial: 4.0e-5, transverse: 1.0e-4}}
  gB:     {mass: 0.20, com: [0, 0, -0.020], inertia: {axial: 4.0e-5, transverse: 1.0e-4}}

# Primary joints: distal D-H, Rz(theta + q) Tz(d) Tx(a) Rx(alpha).
# Secondary joints: a constant D-H placement in the parent's frame; the link spins about z.
joints:
  pitch: {parent: base, child: yoke,   dh: {a: 0, alpha: -90, d: 0,      theta: 0}}
  roll:  {parent: yoke, child: flange, dh: {a: 0, alpha: 0,   d: 0.060,  theta: 0}}
  jA:    {parent: base, child: gA,     dh: {a: 0, alpha: 0,   d: 0.024,  theta: 0}}
  jB:    {parent: base, child: gB,     dh: {a: 0, alpha: 0,   d: -0.024, theta: 0}}

# Gear pairs [motor side, output side]; contact point in the carrier's frame (yoke:
# x1 = x0, y1 = -z0, z1 = y0) at zero joint angles.
gears:
  gAo: {links: [gA, flange], teeth: [24, 32], carrier: yoke, contact: [0, -0.024, 0.018], pressure_angle: 20}
  gBo: {links: [gB, flange], teeth: [24, 32], carrier: yoke, contact: [0, 0.024, 0.018],  pressure_angle: 20}

# A gripper on the tool flange, in the flange's frame.
payload: {mass: 0.5, com: [0, 0, 0.040], inertia: {xx: 3.0e-4, yy: 3.0e-4, zz: 1.5e-4}}

actuators:
  MA: {joint: jA}
  MB: {joint: jB}
