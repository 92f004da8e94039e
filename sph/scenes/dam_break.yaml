name: dam_break
description: >
  Koshizuka et al. (1995) dam break: a water column 0.146 m wide and 0.292 m
  high released at t = 0 in a tank 0.584 m long, run to 1 s. 2D; the wall
  treatment (walls.treatment: wall_layer, free_slip, repulsive) is selectable.
dimension: 2
domain:
  lo: [-0.01, -0.01]
  hi: [0.594, 1.01]
particles:
  spacing: 0.00365            # L / 40: 40 x 80 = 3200 particles
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 24.0}   # c0 = 10 sqrt(2 g 2L): 10 x the largest front speed
fluid:
  - {phase: water, lo: [0.0, 0.0], hi: [0.146, 0.292], hydrostatic_surface: 0.292}
gravity: {magnitude: 9.81}
walls:
  treatment: wall_layer
  repulsive_strength: 14.3    # Monaghan (1994): D = 5 g H, H = 0.292 m
  geometry:
    # closed tank 1 m high: the run-up on the right wall reaches ~0.6 m (v^2/2g at
    # the 2 sqrt(g 2L) front speed); the lid only keeps a stray droplet in the domain
    - {type: polyline, points: [[0.0, 1.0], [0.0, 0.0], [0.584, 0.0], [0.584, 1.0], [0.0, 1.0]]}
physics:
  les: {model: smagorinsky, C_S: 0.01}
  # not in the paper: without it the paper's scheme goes under-dense in the splash up the right
  # wall and stops (docs/findings/dam_break.md; sph/density_diffusion.py, the stability table of
  # validation/benchmarks/dam_break_stability.py). Set physics.density_diffusion=null for the paper's scheme.
  density_diffusion: {delta: 0.1, hydrostatic: true}
time:
  end: 1.0
  output_interval: 0.05
