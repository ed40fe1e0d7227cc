# tutorial-wrist-sized: mechanisms/tutorial-wrist.yaml with the sizing data of
# grmtool report (docs/tutorial.md, step 11): gear module, face width and material,
# bearings at every joint, motor limits. Illustrative catalogue-like numbers.
name: tutorial-wrist-sized
description: 2-dof bevel-gear differential wrist (pitch and roll), both motors on the base
angle_unit: deg
gravity: [0, -9.81, 0]
base: base
end_effector: flange

links:
  base:   {}
  yoke:   {mass: 0.30, com: [0, 0.002, 0.010], inertia: {xx: 4.0e-4, yy: 3.0e-4, zz: 4.0e-4}}
  flange: {mass: 0.15, com: [0, 0, -0.030], inertia: {xx: 6.0e-5, yy: 6.0e-5, zz: 3.0e-5}}
  gA:     {mass: 0.20, com: [0, 0, 0.020],  inertia: {axial: 4.0e-5, transverse: 1.0e-4}}
  gB:     {mass: 0.20, com: [0, 0, -0.020], inertia: {axial: 4.0e-5, transverse: 1.0e-4}}

# new: a bearing arrangement at every joint (at, offset in m; C, C0 in N)
joints:
  pitch: {parent: base, child: yoke,   dh: {a: 0, alpha: -90, d: 0,      theta: 0},
          bearing: {pair: [{type: deep-groove, at: -0.040, C: 4000, C0: 2300, locating: true},
                           {type: deep-groove, at: 0.040, C: 4000, C0: 2300}]}}
  roll:  {parent: yoke, child: flange, dh: {a: 0, alpha: 0,   d: 0.060,  theta: 0},
          bearing: {offset: 0.030,
                    pair: [{type: deep-groove, at: -0.008, C: 2000, C0: 1000, locating: true},
                           {type: deep-groove, at: 0.008, C: 2000, C0: 1000}]}}
  jA:    {parent: base, child: gA,     dh: {a: 0, alpha: 0,   d: 0.024,  theta: 0},
          bearing: {offset: 0.015,
                    pair: [{type: deep-groove, at: -0.006, C: 1500, C0: 700, locating: true},
                           {type: deep-groove, at: 0.006, C: 1500, C0: 700}]}}
  jB:    {parent: base, child: gB,     dh: {a: 0, alpha: 0,   d: -0.024, theta: 0},
          bearing: {offset: -0.015,
                    pair: [{type: deep-groove, at: -0.006, C: 1500, C0: 700, locating: true},
                           {type: deep-groove, at: 0.006, C: 1500, C0: 700}]}}

# new: module (outer), face width and material of each pair
gears:
  gAo: {links: [gA, flange], teeth: [24, 32], carrier: yoke, contact: [0, -0.024, 0.018], pressure_angle: 20,
        module: 1.65 mm, face_width: 6 mm, material: {preset: through-hardened, hardness: 250}}
  gBo: {links: [gB, flange], teeth: [24, 32], carrier: yoke, contact: [0, 0.024, 0.018],  pressure_angle: 20,
        module: 1.65 mm, face_width: 6 mm, material: {preset: through-hardened, hardness: 250}}

payload: {mass: 0.5, com: [0, 0, 0.040], inertia: {xx: 3.0e-4, yy: 3.0e-4, zz: 1.5e-4}}

# new: motor limits (N m; a speed with its unit)
actuators:
  MA: {joint: jA, peak_torque: 1.0, continuous_torque: 0.4, max_speed: 300 rpm}
  MB: {joint: jB, peak_torque: 1.0, continuous_torque: 0.4, max_speed: 300 rpm}
