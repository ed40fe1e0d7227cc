# reducer-arm-sized: a 3-dof arm (waist, shoulder, elbow) whose shoulder and elbow are driven
# through strain-wave reducers and whose waist is driven through a cycloidal reducer, with
# a two-motor bevel-gear differential wrist (pitch and roll). All ratings below are for
# HYPOTHETICAL reducers, bearings and motors (catalogue-like numbers, not a product).
#
# Frames (distal D-H, angles in degrees): z0 up; frame 1 at the top of the column with
# z1 = -y0 (the horizontal shoulder axis); the upper arm (0.40 m) and forearm (0.35 m)
# swing about z1 and z2 (parallel); frame 3 is the wrist centre, z3 the wrist pitch axis;
# the yoke turns about z3 and carries the hand, which rolls about z4 (along the forearm
# at pitch = 0); the hand's frame is 0.10 m out along z4.
#
# Reducers: the input link (motor rotor + wave generator, or the cycloidal input shaft) is
# a secondary link pivoted on the housing, coaxial with the output joint:
#   waist_rv:  input waist_in on the base, output column, housing base, N = -59 (cycloidal)
#   shoulder_hd: input wg_shoulder on the column, output upper_arm, N = -100 (strain-wave,
#              circular spline fixed, flexspline output: reversed)
#   elbow_hd:  input wg_elbow on the upper arm, output forearm, N = -80 (strain-wave)
# Differential: side gears gear_a, gear_b (each on its motor, on the forearm, about the
# pitch axis z3, either side of the wrist centre) mesh with the hand's bevel gear (36:24,
# shaft angle 90°): gear_a and gear_b turning together pitch the yoke, turning opposite
# roll the hand. Contact points in the yoke's frame (z3 = +y4, z4 the roll axis).
#
# Trajectory: reducer-arm-pick.csv, a pick move (quintic, 0.8 s out, 0.4 s dwell, 0.8 s
# back, 0.4 s dwell; every joint returns to its start).
name: reducer-arm-sized
description: 3-dof arm with strain-wave reducers at shoulder and elbow, a cycloidal waist and a bevel-gear differential wrist
angle_unit: deg
gravity: [0, 0, -9.81]
base: base
end_effector: hand

links:     # mass (kg), centre of mass (m) and inertia about it (kg m^2), in the link frame
  base:        {}
  column:      {mass: 6.0, com: [0, -0.17, 0], inertia: {xx: 0.0709, yy: 0.0192, zz: 0.0709}}
  upper_arm:   {mass: 4.0, com: [-0.2, 0, 0], inertia: {xx: 0.005, yy: 0.0558, zz: 0.0558}}
  forearm:     {mass: 2.5, com: [-0.175, 0, 0], inertia: {xx: 0.002, yy: 0.0265, zz: 0.0265}}
  yoke:        {mass: 0.4, com: [0, 0, 0], inertia: {xx: 4.0e-4, yy: 4.0e-4, zz: 3.0e-4}}
  hand:        {mass: 0.6, com: [0, 0, -0.04], inertia: {xx: 6.0e-4, yy: 6.0e-4, zz: 3.0e-4}}
  # input sides: rotor + wave generator / input shaft, axisymmetric, com on the axis
  waist_in:    {mass: 1.2, com: [0, 0, 0], inertia: {axial: 3.0e-4, transverse: 6.0e-4}}
  wg_shoulder: {mass: 0.8, com: [0, 0, 0], inertia: {axial: 1.5e-4, transverse: 3.0e-4}}
  wg_elbow:    {mass: 0.5, com: [0, 0, 0], inertia: {axial: 6.0e-5, transverse: 1.5e-4}}
  # differential side gears with their motors' rotors
  gear_a:      {mass: 0.25, com: [0, 0, 0], inertia: {axial: 2.5e-5, transverse: 4.0e-5}}
  gear_b:      {mass: 0.25, com: [0, 0, 0], inertia: {axial: 2.5e-5, transverse: 4.0e-5}}

payload: {mass: 1.5, com: [0, 0, 0.05], inertia: {xx: 1.5e-3, yy: 1.5e-3, zz: 1.0e-3}}

joints:    # the output bearing of each strain-wave reducer is its crossed-roller bearing
  waist:    {parent: base, child: column, dh: {a: 0, alpha: 90, d: 0.35, theta: 0},
             bearing: {offset: -0.3, moment: {type: four-point-contact, pitch_diameter: 0.12, C: 40000, C0: 60000, elements: 40}}}
  shoulder: {parent: column, child: upper_arm, dh: {a: 0.40, alpha: 0, d: 0, theta: 0},
             bearing: {moment: {type: crossed-roller, pitch_diameter: 0.085, C: 21800, C0: 35800, elements: 40}}}
  elbow:    {parent: upper_arm, child: forearm, dh: {a: 0.35, alpha: 0, d: 0, theta: 0},
             bearing: {moment: {type: crossed-roller, pitch_diameter: 0.064, C: 14600, C0: 22000, elements: 34}}}
  pitch:    {parent: forearm, child: yoke, dh: {a: 0, alpha: 90, d: 0, theta: 90},
             bearing: {pair: [{type: deep-groove, at: -0.04, C: 5100, C0: 2400, locating: true},
                              {type: deep-groove, at: 0.04, C: 5100, C0: 2400}]}}
  roll:     {parent: yoke, child: hand, dh: {a: 0, alpha: 0, d: 0.10, theta: 0},
             bearing: {offset: -0.05, pair: [{type: angular-contact, angle: 25, at: -0.015, C: 6600, C0: 3800, locating: true},
                                            {type: angular-contact, angle: 25, at: 0.015, C: 6600, C0: 3800}]}}
  waist_motor:    {parent: base, child: waist_in, dh: {a: 0, alpha: 0, d: 0.2, theta: 0},
                   bearing: {pair: [{type: deep-groove, at: -0.03, C: 9500, C0: 5000, locating: true},
                                    {type: deep-groove, at: 0.03, C: 9500, C0: 5000}]}}
  shoulder_motor: {parent: column, child: wg_shoulder, dh: {a: 0, alpha: 0, d: 0.1, theta: 0},
                   bearing: {pair: [{type: deep-groove, at: -0.03, C: 7300, C0: 4000, locating: true},
                                    {type: deep-groove, at: 0.03, C: 7300, C0: 4000}]}}
  elbow_motor:    {parent: upper_arm, child: wg_elbow, dh: {a: 0, alpha: 0, d: 0.08, theta: 0},
                   bearing: {pair: [{type: deep-groove, at: -0.025, C: 5100, C0: 2400, locating: true},
                                    {type: deep-groove, at: 0.025, C: 5100, C0: 2400}]}}
  diff_a:   {parent: forearm, child: gear_a, dh: {a: 0, alpha: 0, d: -0.024, theta: 0},
             bearing: {pair: [{type: deep-groove, at: -0.02, C: 4000, C0: 2000, locating: true},
                              {type: deep-groove, at: 0.0, C: 4000, C0: 2000}]}}
  diff_b:   {parent: forearm, child: gear_b, dh: {a: 0, alpha: 0, d: 0.024, theta: 0},
             bearing: {pair: [{type: deep-groove, at: 0.0, C: 4000, C0: 2000, locating: true},
                              {type: deep-groove, at: 0.02, C: 4000, C0: 2000}]}}

reducers:  # ratio N: input turns N times the output, both relative to the housing
  waist_rv:
    {input: waist_in, output: column, housing: base, ratio: -59, kind: cycloidal,
     catalogue: {rated_torque: 300, rated_input_speed: 885 rpm, rated_life: 6000, life_basis: L10,
                 repeated_peak_torque: 750, momentary_peak_torque: 1500,
                 max_input_speed_average: 2000 rpm, max_input_speed_peak: 3500 rpm}}
  shoulder_hd:
    {input: wg_shoulder, output: upper_arm, housing: column, ratio: -100, kind: strain_wave,
     catalogue: {rated_torque: 67, rated_input_speed: 2000 rpm, rated_life: 7000, life_basis: L50,
                 repeated_peak_torque: 180, momentary_peak_torque: 330,
                 max_input_speed_average: 3500 rpm, max_input_speed_peak: 7500 rpm}}
  elbow_hd:
    {input: wg_elbow, output: forearm, housing: upper_arm, ratio: -80, kind: strain_wave,
     catalogue: {rated_torque: 29, rated_input_speed: 2000 rpm, rated_life: 7000, life_basis: L50,
                 repeated_peak_torque: 75, momentary_peak_torque: 127,
                 max_input_speed_average: 3500 rpm, max_input_speed_peak: 8500 rpm}}

gears:     # [actuator side, output side]; contact point in the carrier's (yoke's) frame
  diff_ga: {links: [gear_a, hand], teeth: [36, 24], carrier: yoke, contact: [0, -0.024, 0.036],
            pressure_angle: 20, face_width: 0.008, quality: 9, finish: ground,
            material: {preset: carburized}}
  diff_gb: {links: [gear_b, hand], teeth: [36, 24], carrier: yoke, contact: [0, 0.024, 0.036],
            pressure_angle: 20, face_width: 0.008, quality: 9, finish: ground,
            material: {preset: carburized}}

actuators: # hypothetical servo motors (limits for grmtool report)
  M_waist:    {joint: waist_motor, peak_torque: 6.0, continuous_torque: 2.0, max_speed: 5000 rpm}
  M_shoulder: {joint: shoulder_motor, peak_torque: 3.0, continuous_torque: 1.0, max_speed: 6000 rpm}
  M_elbow:    {joint: elbow_motor, peak_torque: 1.5, continuous_torque: 0.5, max_speed: 6000 rpm}
  M_a:        {joint: diff_a, peak_torque: 2.5, continuous_torque: 1.5, max_speed: 6000 rpm}
  M_b:        {joint: diff_b, peak_torque: 2.5, continuous_torque: 1.5, max_speed: 6000 rpm}

sizing: {life_hours: 20000}
