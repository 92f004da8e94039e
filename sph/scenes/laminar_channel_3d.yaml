name: laminar_channel_3d
description: >
  The laminar open channel of laminar_channel in 3D as in the paper: 40 x 20 x 4
  = 3200 particles, 4 rows across a periodic span of 4 r0. Same fluid, slope and
  analytic profile u(y) = (g sin(theta)/nu)(H y - y^2/2), H = 0.02 m.
  The viscous sums are corrected per particle (lattice_correction: local):
  with the lattice constant the rows, sliding past each other, make the bulk
  too viscous (docs/findings/laminar_channel.md).
dimension: 3
domain:
  lo: [0.0, 0.0, 0.0]
  hi: [0.04, 0.04, 0.004]
  periodic: [true, false, true]
particles:
  spacing: 0.001
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 5.0, c0: 5.0}
fluid:
  - {phase: water, lo: [0.0, 0.0, 0.0], hi: [0.04, 0.02, 0.004], hydrostatic_surface: 0.02}
gravity: {magnitude: 9.81, slope_deg: 15.0}
physics:
  lattice_correction: local   # sph/viscosity.py; the 2D scene keeps lattice (docs/findings/laminar_channel.md)
walls:
  treatment: wall_layer
  geometry:
    - {type: plane, point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0]}
time:
  end: 0.3
  output_interval: 0.02
