name: laminar_channel
description: >
  Laminar open-channel flow down a 15 degree slope (half plane Poiseuille):
  periodic along the flow, bottom wall with the wall layer, free surface on
  top. Analytic steady state u(y) = (g sin(theta)/nu)(H y - y^2/2), H = 0.02 m,
  u_max = 0.1016 m/s, Re = u_max H / nu = 0.41. 2D, 40 x 20 particles (the
  paper's 3200 = 40 x 20 x 4 in 3D: see laminar_channel_3d). A viscous fluid
  (nu = 5e-3 m2/s) so that the viscous time H^2/nu = 0.08 s is short.
dimension: 2
domain:
  lo: [0.0, 0.0]
  hi: [0.04, 0.04]
  periodic: [true, false]
particles:
  spacing: 0.001
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 5.0, c0: 5.0}   # c0 ~ 10 x max(u_max, sqrt(g H cos(theta)) = 0.44 m/s)
fluid:
  - {phase: water, lo: [0.0, 0.0], hi: [0.04, 0.02], hydrostatic_surface: 0.02}
gravity: {magnitude: 9.81, slope_deg: 15.0}
walls:
  treatment: wall_layer
  geometry:
    - {type: plane, point: [0.0, 0.0], normal: [0.0, 1.0]}
time:
  end: 0.3
  output_interval: 0.02
