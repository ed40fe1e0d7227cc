# tutorial-wrist-sized: mechanisms/tutorial-wrist.yaml with the sizing data of
# grmtool report (docs/tutorial.md, step 11): gear module, face width and material,
# bearings at every joint, motor limits. Illustrative catalogue-like numbers.
name: tutorial-wrist-sized
description: 2-dof bevel-gear differential wrist (pitch and roll), both motors on the base
angle_unit: deg
units: {length: mm, inertia: kg mm^2}
gravity: [0, -9.81, 0]
base: base
end_effector: flange

links:
  base:   {}
  yoke:   {mass: 0.30, com: [0, 0, 10], inertia: {xx: 400, yy: 300, zz: 400}}
  flange: {mass: 0.15, com: [0, 0, -30], inertia: {xx: 60, yy: 60, zz: 30}}
  gA:     {mass: 0.20, com: [0, 0, 20], inertia: {axial: 40, transverse: 100}}
  gB:     {mass: 0.20, com: [0, 0, -20], inertia: {axial: 40, transverse: 100}}

# new: a bearing arrangement at every joint (at, offset in mm; C, C0 in N)
joints:
  pitch: {parent: base, child: yoke,   dh: {a: 0, alpha: -90, d: 0,   theta: 0},
          bearing: {pair: [{type: deep-groove, at: -40, C: 4000, C0: 2300, locating: true},
                           {type: deep-groove, at: 40, C: 4000, C0: 2300}]}}
  roll:  {parent: yoke, child: flange, dh: {a: 0, alpha: 0,   d: 60,  theta: 0},
          bearing: {offset: -30,
                    pair: [{type: deep-groove, at: -8, C: 2000, C0: 1000, locating: true},
                           {type: deep-groove, at: 8, C: 2000, C0: 1000}]}}
  jA:    {parent: base, child: gA,     dh: {a: 0, alpha: 0,   d: 24,  theta: 0},
          bearing: {offset: 15,
                    pair: [{type: deep-groove, at: -6, C: 1500, C0: 700, locating: true},
                           {type: deep-groove, at: 6, C: 1500, C0: 700}]}}
  jB:    {parent: base, child: gB,     dh: {a: 0, alpha: 0,   d: -24, theta: 0},
          bearing: {offset: -15,
                    pair: [{type: deep-groove, at: -6, C: 1500, C0: 700, locating: true},
                           {type: deep-groove, at: 6, C: 1500, C0: 700}]}}

# new: module (outer, mm), face width (mm) and material of each pair
gears:
  gAo: {links: [gA, flange], teeth: [24, 32], carrier: yoke, contact: [0, -24, 18], pressure_angle: 20,
        module: 1.65, face_width: 6, material: {preset: through-hardened, hardness: 250}}
  gBo: {links: [gB, flange], teeth: [24, 32], carrier: yoke, contact: [0, 24, 18],  pressure_angle: 20,
        module: 1.65, face_width: 6, material: {preset: through-hardened, hardness: 250}}

payload: {mass: 0.5, com: [0, 0, 40], inertia: {xx: 300, yy: 300, zz: 150}}

# new: motor limits (N m; a speed with its unit)
actuators:
  MA: {joint: jA, peak_torque: 1.0, continuous_torque: 0.4, max_speed: 300 rpm}
  MB: {joint: jB, peak_torque: 1.0, continuous_torque: 0.4, max_speed: 300 rpm}
