name: turbulent_channel_free_surface
description: >
  The paper's turbulent open channel (case 2) with its free surface: box
  4H x H x H, H = 0.1 m, water, periodic in x and z, the wall-layer wall model
  at the bed, driven by gravity on the slope, u*^2 = g H sin(theta):
  u* = 0.008 m/s, Re_tau = u* H / nu = 800 (nu = 1e-6 m2/s). The sound speed
  is set by gravity, not by the flow: the hydrostatic column needs
  c0 >= 10 sqrt(g H) ~ 10 m/s (at 2 m/s the bed is compressed 15 % at rest),
  so each step is ~5 x shorter than in the lid variant (turbulent_channel),
  which drops the surface for a free-slip lid and the slope for a body force.
  Starts from the log law (u_max = 0.172 m/s at the surface) plus a
  divergence-free perturbation of RMS 0.5 u* (sph/initial_velocity.py);
  delta-SPH on (without it the probe of issue 12 grew acoustic noise of
  ~8.5 u* within 4 s). H/u* = 12.5 s.
dimension: 3
domain:
  lo: [0.0, 0.0, 0.0]
  hi: [0.4, 0.15, 0.1]            # 0.05 m of headroom above the surface
  periodic: [true, false, true]
particles:
  spacing: 0.01                    # H/10: 40 x 10 x 10 = 4000 particles (the workflow sets its own)
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 10.0}   # c0 ~ 10 sqrt(g H) = 9.9 m/s
fluid:
  - phase: water
    lo: [0.0, 0.0, 0.0]
    hi: [0.4, 0.1, 0.1]
    hydrostatic_surface: 0.1
    velocity:
      profile: log_law
      u_star: 0.008
      depth: 0.1
      bed: 0.0
      perturbation: {amplitude: 0.004, seed: 12}   # RMS 0.5 u*
gravity: {magnitude: 9.81, slope_deg: 0.003737950959672238}   # asin(u*^2/(g H)): g sin(theta) = 6.4e-4 m/s2
physics:
  les: {model: smagorinsky}
  density_diffusion: {delta: 0.1}
walls:
  treatment: wall_layer
  # issue 12 item 3 (sph/boundaries.py), as turbulent_channel: tau_w over the layer's volume, the
  # gradient (16) renormalised at the wall, the wall shear implicit (docs/findings/turbulent_channel.md)
  wall_stress: layer
  gradient_correction: true
  friction: implicit
  # no unreturned tangential pressure correction: without it the momentum budget closes on the wall law alone
  tangential_pressure_correction: false
  geometry:
    - {type: plane, point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0]}
time:
  end: 20.0
  output_interval: 0.25
