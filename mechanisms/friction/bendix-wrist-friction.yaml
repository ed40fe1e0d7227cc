# The shipped Bendix wrist with typical friction coefficients (docs/friction.md).
name: bendix-wrist-friction
description: 'The Bendix wrist (bendix-wrist.yaml) with typical friction: mu = 0.05
  on every mesh (ISO/TR 14179-2 tooth loss), ball bearings mu = 0.0015 on a 30 mm
  diameter with 0.02 N m seal drag at every joint, and rotor friction 2e-4 N m s/rad
  + 0.01 N m on every motor (docs/friction.md).'
angle_unit: deg
gravity:
- 0
- 0
- -9.81
base: base
end_effector: roll2
links:
  base: {}
  roll1:
    mass: 1.4
    com:
    - 0.004
    - 0.035
    - 0
    inertia:
      xx: 0.0022
      yy: 0.0016
      zz: 0.002
      xy: -5.0e-05
  pitch:
    mass: 0.5
    com:
    - 0
    - 0
    - 0.012
    inertia:
      xx: 0.0003
      yy: 0.00025
      zz: 0.00018
  roll2:
    mass: 0.35
    com:
    - 0
    - 0
    - -0.03
    inertia:
      xx: 0.00012
      yy: 0.00012
      zz: 4.0e-05
  g4:
    mass: 0.45
    com:
    - 0
    - 0
    - -0.04
    inertia:
      axial: 3.0e-05
      transverse: 0.00025
  g5:
    mass: 0.35
    com:
    - 0
    - 0
    - -0.04
    inertia:
      axial: 0.00035
      transverse: 0.0003
  g7:
    mass: 0.22
    com:
    - 0
    - 0
    - -0.05
    inertia:
      axial: 8.0e-05
      transverse: 0.00022
  g6:
    mass: 0.12
    com:
    - 0
    - 0
    - 0
    inertia:
      axial: 1.5e-05
      transverse: 2.0e-05
  g8:
    mass: 0.14
    com:
    - 0
    - 0
    - -0.007
    inertia:
      axial: 2.0e-05
      transverse: 1.8e-05
joints:
  j1:
    parent: base
    child: roll1
    dh:
      a: 0
      alpha: -90
      d: 0.09
      theta: 0
    bearing:
      offset: 0.05
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j2:
    parent: roll1
    child: pitch
    dh:
      a: 0
      alpha: 90
      d: 0
      theta: 0
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j3:
    parent: pitch
    child: roll2
    dh:
      a: 0
      alpha: 0
      d: 0.06
      theta: 0
    bearing:
      offset: 0.03
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j4:
    parent: base
    child: g4
    dh:
      a: 0.075
      alpha: 0
      d: 0.02
      theta: 180
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j5:
    parent: base
    child: g5
    dh:
      a: 0
      alpha: 0
      d: 0.0735
      theta: 0
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j7:
    parent: base
    child: g7
    dh:
      a: 0
      alpha: 0
      d: 0.0675
      theta: 0
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j6:
    parent: roll1
    child: g6
    dh:
      a: 0
      alpha: 0
      d: 0.03
      theta: 0
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
  j8:
    parent: roll1
    child: g8
    dh:
      a: 0
      alpha: 180
      d: -0.03
      theta: 0
    bearing:
      friction:
        mu: 0.0015
        diameter: 30 mm
        drag: 0.02
gears:
  g41:
    links:
    - g4
    - roll1
    teeth:
    - 20
    - 80
    carrier: base
    contact:
    - -0.06
    - 0
    - 0.02
    pressure_angle: 20
    friction:
      mu: 0.05
  g56:
    links:
    - g5
    - g6
    teeth:
    - 60
    - 22
    carrier: roll1
    contact:
    - 0
    - 0.0165
    - 0.045
    pressure_angle: 20
    friction:
      mu: 0.05
  g78:
    links:
    - g7
    - g8
    teeth:
    - 36
    - 30
    carrier: roll1
    contact:
    - 0
    - 0.0225
    - -0.027
    pressure_angle: 20
    friction:
      mu: 0.05
  g63:
    links:
    - g6
    - roll2
    teeth:
    - 20
    - 24
    carrier: pitch
    contact:
    - 0
    - 0.018
    - 0.015
    pressure_angle: 20
    friction:
      mu: 0.05
  g83:
    links:
    - g8
    - roll2
    teeth:
    - 20
    - 24
    carrier: pitch
    contact:
    - 0
    - -0.018
    - 0.015
    pressure_angle: 20
    friction:
      mu: 0.05
payload:
  mass: 0.8
  com:
  - 0
  - 0.01
  - 0.05
  inertia:
    xx: 0.0009
    yy: 0.0008
    zz: 0.0005
actuators:
  M1:
    joint: j4
    friction:
      viscous: 0.0002
      coulomb: 0.01
  M2:
    joint: j7
    friction:
      viscous: 0.0002
      coulomb: 0.01
  M3:
    joint: j5
    friction:
      viscous: 0.0002
      coulomb: 0.01
friction_speed_scale: 0.01
