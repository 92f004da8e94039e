name: turbulent_channel
description: >
  Turbulent open channel at Re_tau = 800 (paper case 2) in the form of its
  OpenFOAM twin (foam_cases/turbulent_channel): box 4H x H x H, H = 0.1 m,
  water, periodic in x and z, the wall-layer wall model at the bed and a
  free-slip lid at y = H instead of the free surface, driven by a streamwise
  body force u*^2/H = 6.4e-4 m/s2 alone (no gravity across the flow), so
  u* = 0.008 m/s, Re_tau = u* H / nu = 800. Without a hydrostatic column the
  sound speed follows the flow, c0 = 10 U_max ~ 2 m/s (log law at the lid:
  0.172 m/s), five times the time step of the free-surface variant
  (turbulent_channel_free_surface, c0 = 10 m/s); at Froude 0.16 the surface
  hardly moves. Starts from the log law plus a divergence-free perturbation
  of RMS 0.5 u* (sph/initial_velocity.py). H/u* = 12.5 s.
dimension: 3
domain:
  lo: [0.0, 0.0, 0.0]
  hi: [0.4, 0.1, 0.1]
  periodic: [true, false, true]
particles:
  spacing: 0.01                    # H/10: 40 x 10 x 10 = 4000 particles (the workflow sets its own)
  # the paper's h = 1.3 r0.  A wider kernel (--set particles.h_over_spacing=1.8) lowers SPH's
  # zeroth-order error on a disordered arrangement (Read, Hayfield & Agertz 2010; Dehnen & Aly 2012),
  # whose mean part in shear is the stress the pressure pairs carry between rows; it delays the wall
  # layer's drift, it does not stop it.  Measured: docs/findings/turbulent_channel.md
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 2.0}   # 10 x the log law's 0.172 m/s at the lid
fluid:
  - phase: water
    lo: [0.0, 0.0, 0.0]
    hi: [0.4, 0.1, 0.1]
    velocity:
      profile: log_law
      u_star: 0.008
      depth: 0.1
      bed: 0.0
      perturbation: {amplitude: 0.004, seed: 12}   # RMS 0.5 u*
gravity: {magnitude: 0.0}
body_force: [6.4e-4, 0.0, 0.0]     # u*^2 / H: the bed stress rho u*^2 balances it per unit bed area
physics:
  les: {model: smagorinsky}
  density_diffusion: {delta: 0.1}
walls:
  treatment: wall_layer
  # issue 12 item 3 (sph/boundaries.py): tau_w over the layer's volume (the printed u*^2/r0 per
  # particle over-drives the bed once the layer disorders), the gradient (16) renormalised at the
  # wall, the wall shear implicit
  wall_stress: layer
  gradient_correction: true
  friction: implicit
  # no unreturned tangential pressure correction: no neighbour feels it back, so it feeds the bed's
  # rows; without it the momentum budget closes on the wall law alone
  tangential_pressure_correction: false
  # The wall layer's remedy (off here, the paper's scheme; the workflow's variant layer_remedy):
  #   --set walls.wall_law_height=first_row --set 'physics.shifting={region: wall_layer}'
  # the wall law solved no closer than r0/2 (sph/boundaries.py, _wall_shear) and the layer's particles
  # shifted against their mirror images (sph/shifting.py), which bounds the walk v_n = -r_n div_t that
  # piles them against the bed.  Measured: docs/findings/turbulent_channel.md
  geometry:
    - {type: plane, point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0]}
    - {type: plane, point: [0.0, 0.1, 0.0], normal: [0.0, -1.0, 0.0], treatment: free_slip}   # the lid
time:
  end: 20.0
  output_interval: 0.25
