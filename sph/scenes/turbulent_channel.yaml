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
  # the paper's h = 1.3 r0.  A wider kernel is the option this channel's numbers support (issue 12,
  # H/8, LES, 25-150 s, one thread; python -m validation.turbulent_channel --window 25 150 --stress):
  #   h/r0   log law rel. L2 (halves)   u*_wall/u* (halves)    U_b halves      -rho u'v' share at y/H 0.375/0.5   wall
  #   1.3    0.042 (0.034 / 0.051)      0.966 (0.960 / 0.973)  0.1556/0.1591   26 % / 27 %                        1,103 s
  #   1.5    0.027 (0.027 / 0.027)      1.006 (0.984 / 1.029)  0.1560/0.1556   42 % / 50 %                        1,081 s
  #   1.8    0.023 (0.023 / 0.024)      1.001 (0.990 / 1.014)  0.1549/0.1551   48 % / 55 %                        1,361 s
  # and at H/10 (window 25-100 s, the bulk still rising 0.6-2.1 % between the halves):
  #   1.3    0.051 (0.041 / 0.061)      0.938 (0.946 / 0.928)                  23 % / 23 % (y/H 0.3/0.4)
  #   1.5    0.043 (0.045 / 0.042)      0.978 (0.959 / 0.995)                  41 % / 50 %                        1,515 s
  #   1.8    0.032 (0.032 / 0.032)      0.984 (0.972 / 0.995)                  47 % / 57 %                        1,854 s
  # (share: of the stress the pressure pairs, viscous pairs and -rho u'v' carry across the plane
  # together; the rest: the pressure pairs, and ~5-10 % the viscous ones)
  # (--set particles.h_over_spacing=1.8).  More neighbours lower SPH's zeroth-order error on a
  # disordered arrangement (Read, Hayfield & Agertz 2010; Dehnen & Aly 2012), whose mean part in
  # shear is the stress the pressure pairs carry between rows; the RMS stays about
  # half of Nezu & Nakagawa's at every h.  It delays the wall layer's drift, it does not stop it:
  # at 1.8 r0, H/8, run on to 300 s the first row comes 5.7 -> 4.8 mm from the bed, u*_wall stays
  # 1.03 u* and the bulk falls 0.1544 -> 0.1423 m/s (window 150-300 s: log law 0.050, halves
  # 0.034 / 0.069).  Kept at the paper's value here.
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
  # issue 12 item 3 (sph/boundaries.py): tau_w over the layer's volume (lid, H/10, 12-20 s: the bed's
  # wall-law force 0.99-1.00 rho u*^2 per bed area; the printed u*^2/r0 per particle grew to 1.24 as
  # the layer disordered), the gradient (16) renormalised at the wall, the wall shear implicit
  wall_stress: layer
  gradient_correction: true
  friction: implicit
  # no unreturned tangential pressure correction: with it the bed's rows gained +0.14-0.18 rho u*^2 per
  # bed area (lid, H/10, 12-20 s); without it the momentum budget closes on the wall law alone
  tangential_pressure_correction: false
  # The wall layer's remedy (off here, the paper's scheme; the workflow's variant layer_remedy):
  #   --set walls.wall_law_height=first_row --set 'physics.shifting={region: wall_layer}'
  # the wall law solved no closer than r0/2 (sph/boundaries.py, _wall_shear) and the layer's particles
  # shifted against their mirror images (sph/shifting.py), which bounds the walk v_n = -r_n div_t that
  # piles them against the bed.  H/8, LES, h = 1.3 r0, 0-300 s, one thread (3-4 jobs on 2 cores):
  #   run                     window     log law rel. L2 (halves)   u*_wall/u* (halves)    U_b halves      wall
  #   as printed              25-150 s   0.042 (0.034 / 0.051)      0.966 (0.960 / 0.973)  0.1556/0.1591
  #                           125-275 s  0.053 (0.051 / 0.059)      1.013                  (falls 0.1596 -> 0.1507)
  #   wall law at r0/2        25-150 s   0.045 (0.031 / 0.059)      0.936 (0.945 / 0.926)  0.1563/0.1621   1,352 s
  #                           150-300 s  0.090 (0.084 / 0.096)      0.975 (0.959 / 0.991)  0.1675/0.1701
  #   both (the remedy)       25-150 s   0.026 (0.025 / 0.028)      0.986 (0.990 / 0.983)  0.1540/0.1557   1,704 s
  #                           150-300 s  0.031 (0.030 / 0.033)      0.989 (0.985 / 0.993)  0.1574/0.1588
  # With both the layer holds (331-347 particles, first row 5.7-6.4 mm from the bed to 300 s, where as
  # printed it fell to 3.9 mm with 387), the log law passes 5 % in both windows, and the bulk still creeps
  # up (+1 % a window).  The floor alone lets the bulk run away to 0.171 m/s: the crowded layer's extra
  # drag had been holding it.  Shifting alone (wall law at r_n): the uniform layer's particles near the
  # bed brake the flow (bulk 0.1533 -> 0.1455 m/s by 150 s).  At h = 1.8 r0 the images' restoring is
  # ~10 x weaker, the layer is not held (first row 3.6-4.9 mm) and the bulk rose 0.1548 -> 0.1664 by 300 s.
  geometry:
    - {type: plane, point: [0.0, 0.0, 0.0], normal: [0.0, 1.0, 0.0]}
    - {type: plane, point: [0.0, 0.1, 0.0], normal: [0.0, -1.0, 0.0], treatment: free_slip}   # the lid
time:
  end: 20.0
  output_interval: 0.25
