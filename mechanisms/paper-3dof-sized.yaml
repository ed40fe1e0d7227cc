# paper-3dof-sized: mechanisms/paper-3dof.yaml (the paper's 3-dof arm) with the optional
# sizing keys of `grmtool report` (docs/sizing.md): gear modules, face widths and
# materials, a bearing arrangement per joint, motor limits, and report defaults.
# The dynamics are the same as paper-3dof's; only the report reads these keys.
#
#   grmtool report mechanisms/paper-3dof-sized.yaml mechanisms/paper-3dof-reach.csv --out out/paper-3dof-report
#
# The parts are illustrative catalogue-like numbers (not a vendor's data): check a real
# choice against its catalogue's C, C0, f0 and pitch diameter.
name: paper-3dof-sized
description: 3-dof geared arm of the paper, Fig. 1 (numbers ours), with gear, bearing and motor data for grmtool report
angle_unit: deg
gravity: [0, 0, -9.81]
base: base                      # the fixed link
end_effector: hand              # the chain runs base -> ... -> hand

# Links: primary links (column, upper, hand) carry full inertia tensors about their centre
# of mass in their own (distal D-H) frame; secondary links (m4..shaft7) are axisymmetric:
# com on their z axis, inertia {axial, transverse}.
links:                          # mass properties about the centre of mass, in the link frame
  base: {}
  column: {mass: 6.0, com: [0, -0.15, 0], inertia: {xx: 0.06, yy: 0.02, zz: 0.06}}
  upper:  {mass: 4.0, com: [-0.25, 0, 0], inertia: {xx: 0.004, yy: 0.09, zz: 0.09}}
  hand:   {mass: 1.5, com: [0, 0, 0],     inertia: {xx: 0.003, yy: 0.003, zz: 0.003}}
  m4:     {mass: 0.8, com: [0, 0, 0],     inertia: {axial: 2.0e-4, transverse: 4.0e-4}}
  m5:     {mass: 1.2, com: [0, 0, 0],     inertia: {axial: 1.5e-3, transverse: 1.0e-3}}
  m6:     {mass: 0.9, com: [0, 0, 0],     inertia: {axial: 5.0e-4, transverse: 4.0e-4}}
  shaft7: {mass: 0.5, com: [0, 0, -0.25], inertia: {axial: 1.0e-4, transverse: 1.1e-2}}


# Joints: primary joints use the distal D-H convention (frame i at the distal end of link
# i, joint i turning about z_{i-1}); a secondary link's frame is a constant D-H placement
# in its carrier's frame and it spins about its own z. j6 and j7 move their bearing
# centres along the axis with bearing.offset.
joints:                         # parent -> child; D-H of the child's frame from the parent's
  waist:    {parent: base,   child: column, dh: {a: 0,     alpha: 90, d: 0.40,  theta: 0},
             bearing: {moment: {type: crossed-roller, pitch_diameter: 0.085, C: 20000, C0: 25000, elements: 40}}}
  shoulder: {parent: column, child: upper,  dh: {a: 0.50,  alpha: 0,  d: 0,     theta: 0},
             bearing: {pair: [{type: deep-groove, at: -0.03, C: 13300, C0: 8300, f0: 15, locating: true, elements: 11},
                              {type: deep-groove, at: 0.03, C: 13300, C0: 8300, f0: 15, elements: 11}]}}
  elbow:    {parent: upper,  child: hand,   dh: {a: 0,     alpha: 90, d: 0,     theta: 0},
             bearing: {moment: {type: four-point-contact, pitch_diameter: 0.05, C: 6000, C0: 6500, elements: 30}}}
  j4:       {parent: base,   child: m4,     dh: {a: -0.10, alpha: 0,  d: -0.05, theta: 0},
             bearing: {pair: [{type: deep-groove, at: -0.02, C: 6800, C0: 3350, f0: 14, locating: true},
                              {type: deep-groove, at: 0.02, C: 6800, C0: 3350, f0: 14}]}}
  j5:       {parent: base,   child: m5,     dh: {a: 0,     alpha: 0,  d: 0,     theta: 0},
             bearing: {pair: [{type: tapered-roller, angle: 14, at: -0.05, C: 43000, C0: 50000, locating: true},
                              {type: cylindrical-roller, at: 0.03, C: 44000, C0: 48000}]}}
  j6:       {parent: column, child: m6,     dh: {a: 0,     alpha: 0,  d: -0.08, theta: 0},
             bearing: {offset: 0.02,
                       pair: [{type: deep-groove, at: -0.015, C: 4620, C0: 1960, locating: true},
                              {type: deep-groove, at: 0.015, C: 4620, C0: 1960}]}}
  j7:       {parent: upper,  child: shaft7, dh: {a: 0,     alpha: 90, d: 0,     theta: 90},
             bearing: {offset: -0.25,
                       pair: [{type: angular-contact, angle: 25, at: -0.2, C: 7000, C0: 4000, locating: true},
                              {type: deep-groove, at: 0.2, C: 4620, C0: 1960}]}}


# Gear pairs, listed [actuator side, output side]; contact points are in the carrier's
# frame at zero primary joint angles.
gears:                          # [actuator side, output side]; contact point in the carrier's frame
  # spur 20:80, module 2 mm; pinion 300 HB, gear 250 HB through-hardened steel (grade 1)
  g41: {links: [m4, column],  teeth: [20, 80], carrier: base,   contact: [-0.08, 0, -0.05],  pressure_angle: 20,
        module: 0.002, face_width: 0.020, quality: 8, finish: hobbed,
        material: {preset: through-hardened, hardness: 300}, material_k: {preset: through-hardened, hardness: 250}}
  # straight bevel 40:20, outer module 3.4 mm (mean 3 mm at the contact point), carburized
  g52: {links: [m5, upper],   teeth: [40, 20], carrier: column, contact: [0, -0.03, 0.06],   pressure_angle: 20,
        module: 0.0034, face_width: 0.018, quality: 9, finish: ground,
        material: {preset: carburized}, factors: {mounting: precision, crowned: true}}
  # the wrist bevels carry little load: acetal (POM) and nylon. The presets carry no flank
  # (contact) rating, so this example gives one: an illustrative allowable, not a datum;
  # rate plastic flanks to VDI 2736 or the resin maker's data for your temperature and speed
  g67: {links: [m6, shaft7],  teeth: [20, 40], carrier: upper,  contact: [-0.46, 0, -0.08],  pressure_angle: 20,
        face_width: 0.012, finish: cast, material: {preset: pom, contact_allowable: 40.0e+6}}
  g73: {links: [shaft7, hand], teeth: [20, 40], carrier: upper, contact: [-0.05, 0, -0.025], pressure_angle: 20,
        face_width: 0.008, finish: cast, material: {preset: nylon, contact_allowable: 35.0e+6}}


# Actuators: three motors for three primary joints (structure matrix det = 8).
actuators:                      # a motor on a joint; limits are optional and feed the report
  M1: {joint: j4, peak_torque: 25, continuous_torque: 12, max_speed: 10, max_power: 150}
  M2: {joint: j5, peak_torque: 80, continuous_torque: 45, max_speed: 3, max_power: 150}
  M3: {joint: j6, peak_torque: 0.5, continuous_torque: 0.2, max_speed: 25, max_power: 10}


# Defaults of grmtool report (each is the built-in default except the life): the duty
# cycle is repeated for life_hours; required safety factors; AGMA reliability; S-N
# exponents of the gear load equivalence.
sizing: {life_hours: 10000, static_safety: 2.0, bending_safety: 1.5, contact_safety: 1.2,
         reliability: 0.99, bending_exponent: 8.7, contact_exponent: 6.6}
