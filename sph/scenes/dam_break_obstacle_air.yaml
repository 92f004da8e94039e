name: dam_break_obstacle_air
description: >
  Dam break against an obstacle on the floor, the geometry of OpenFOAM's
  interFoam damBreak tutorial (paper case 4; Koshizuka et al. 1995 series):
  tank 0.584 m x 0.584 m, water column 0.1461 m wide x 0.292 m high at the
  left wall, obstacle 0.024 m wide x 0.048 m high at x = 0.292 .. 0.316 m
  (a box wall). With air particles placed only where air gets trapped, as
  in the paper: from the floor up to a third of the column height
  (0.292/3 = 0.0973 m) over the whole floor beside the column, around the
  obstacle. Air density 1/20 of water as in the paper (phases.air.rho0; real
  air is 1/1000, see validation/benchmarks/dam_break_stability.py). The interpolated
  density midway between the phases is the free surface. Twin:
  foam_cases/dam_break_obstacle (VOF, air everywhere). 2D, run to 1 s.
dimension: 2
domain:
  lo: [-0.01, -0.01]
  hi: [0.594, 0.594]
particles:
  spacing: 0.00365            # L / 40, as dam_break
  h_over_spacing: 1.3
phases:
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 24.0}   # c0 = 10 sqrt(2 g 2L): 10 x the largest front speed
  # the paper's lowered air density; mu of air (1.8e-5 Pa s).
  # c0_air = u_max sqrt((rho_w/rho_air) / eps_air) = 2.39 sqrt(20/0.05) = 47.9 m/s (20 u_max):
  # the water presses on the air with pressures of order rho_w u_max^2, which compress it by
  # (rho_w/rho_air) (u_max/c0_air)^2; eps_air = 5 % keeps that well inside the 30 % density
  # band (water: 1 % at c0 = 10 u_max); c0_air = c0_water over-compresses the trapped air, and
  # B_air = B_water would shorten the step. Another density ratio needs its own c0_air
  # (validation.benchmarks.dam_break_stability.air_c0: 1/100 -> 107 m/s, 1/1000 -> 338.5 m/s); how each ran:
  # docs/findings/dam_break_obstacle.md (the stability table's rows).
  air: {rho0: 50.0, mu: 1.8e-5, c0: 47.9}
fluid:
  - {phase: water, lo: [0.0, 0.0], hi: [0.1461, 0.292], hydrostatic_surface: 0.292}
  # the air block overlaps the obstacle: particles inside it are not placed.
  # Real air (1/1000): this layer has a free surface of its own, where stray air particles fly
  # off and expand; real air needs air filling the tank, as the twin's, and physics.shifting: {}
  # (the rows of validation/benchmarks/air_robustness.py, FILLED; docs/findings/dam_break_obstacle.md)
  - {phase: air, lo: [0.1461, 0.0], hi: [0.584, 0.0973], hydrostatic_surface: 0.0973}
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
  # not in the paper: (p_a + p_b)/(rho_a rho_b) (Colagrossi & Landrini 2003) instead of (8)'s
  # p_a/rho_a^2 + p_b/rho_b^2, which pushes the water face into the air (sph/forces.py;
  # docs/findings/dam_break_obstacle.md)
  pressure_gradient: interface
  # not in the paper: rho >= rho_0 (Hughes & Graham 2010; sph/density_diffusion.py): without it the
  # splash goes under-dense; the price is a density that only ratchets up
  # (docs/findings/dam_break_obstacle.md)
  density_floor: true
time:
  end: 1.0
  output_interval: 0.05
