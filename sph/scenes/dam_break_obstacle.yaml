name: dam_break_obstacle
description: >
  Dam break against an obstacle on the floor, the geometry of OpenFOAM's
  interFoam damBreak tutorial (paper case 4; Koshizuka et al. 1995 series):
  tank 0.584 m x 0.584 m, water column 0.1461 m wide x 0.292 m high at the
  left wall, obstacle 0.024 m wide x 0.048 m high at x = 0.292 .. 0.316 m
  (a box wall). Water only; the variant with trapped air is
  dam_break_obstacle_air. Twin: foam_cases/dam_break_obstacle. 2D, run to 1 s.
dimension: 2
domain:
  lo: [-0.01, -0.01]
  hi: [0.594, 0.594]
particles:
  spacing: 0.00365            # L / 40, as dam_break
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 24.0}   # c0 = 10 sqrt(2 g 2L): 10 x the largest front speed
fluid:
  - {phase: water, lo: [0.0, 0.0], hi: [0.1461, 0.292], hydrostatic_surface: 0.292}
gravity: {magnitude: 9.81}
walls:
  treatment: wall_layer
  repulsive_strength: 14.3    # Monaghan (1994): D = 5 g H, H = 0.292 m
  # the obstacle's edges are convex: the support face by face, and no wall layer past an edge,
  # where the jet must be free to separate (sph/walls.py); with the default (faces) the layer
  # turns the jet round the top corner (docs/findings/dam_break_obstacle.md)
  corners: exact
  geometry:
    # closed tank (the tutorial's top is an open atmosphere patch; the lid keeps
    # a stray droplet in the domain and is 0.29 m above the highest water at rest)
    - {type: polyline, points: [[0.0, 0.584], [0.0, 0.0], [0.584, 0.0], [0.584, 0.584], [0.0, 0.584]]}
    - {type: box, lo: [0.292, -0.01], hi: [0.316, 0.048]}
physics:
  les: {model: smagorinsky, C_S: 0.01}
  density_diffusion: {delta: 0.1, hydrostatic: true}   # as dam_break (not in the paper)
time:
  end: 1.0
  output_interval: 0.05
