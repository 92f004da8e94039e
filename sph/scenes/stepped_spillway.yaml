name: stepped_spillway
description: >
  Skimming flow down a 15 degree stepped chute, 4 steps (paper case 5, after
  Yasuda, Ohtsu & Takahashi 2004), water and air, 2D. The geometry of the
  interFoam twin foam_cases/stepped_spillway (system/caseParameters, geometry):
  steps h = 0.05 m, treads l = h / tan(15 deg) = 0.1866 m, step edges at
  (k l, (4 - k) h), k = 0..4, a flat tail 0.3 m long, outlet at x = 4 l + 0.3
  = 1.0464 m, top of the twin's domain y = 0.3 m. Water enters above the top
  step edge (0, 0.2 m) along the pseudo-bottom with the smooth-wall log law of
  u* = 0.2 m/s over the uniform-flow depth d = u*^2 / (g sin 15 deg) =
  0.01575 m (mean 4.553 m/s, surface 5.043 m/s, q = 0.0717 m2/s, Froude 11.6;
  regime numbers: validation/benchmarks/stepped_spillway.py). Air fills a layer 0.03 m
  thick above the water under a lid parallel to the chute (not the twin's
  open atmosphere 0.1 m above the top edge, nor the paper's four rows: a
  closed air region is what lets a background pressure keep the water out of
  tension over the step cavities, see physics), fed by an air inflow between
  the water inflow and the lid; one outflow up to the lid takes water and
  air. The run starts near the skimming state (the twin starts from an empty
  chute): step cavities full of water at rest, a layer d deep moving at the
  mean speed along the pseudo-bottom and the tail, the air above moving at
  half the water's surface speed. Air density 1/20 of water (the paper's).
  Run to 1 s as the twin; a pass over the chute and tail takes 0.236 s.
dimension: 2
domain:
  # x from -0.04 (the inflow buffers, 4 r0 thick upstream along the slope, fit up to
  # r0 = 5 mm) to the outlet + 0.025 (the outflow buffer, up to r0 = 6 mm); y to the
  # twin's top, 0.3 m (the lid keeps every particle below 0.255 m)
  lo: [-0.04, -0.01]
  hi: [1.0714101615, 0.3]
particles:
  # 8 rows across the inflow depth d = 0.01575 m (row spacing d/8 = 1.97 mm): the least
  # that carries the log law (issue 9); the workflow sets its own spacings
  spacing: 0.002
  h_over_spacing: 1.3
phases:
  # c0 = 50 m/s: 11 x the inflow's mean speed, 10 x its surface speed (5.04 m/s); the flow
  # speeds up to ~5.5 m/s at the toe (a 0.2 m drop), so |rho/rho_0 - 1| ~ (5.5/50)^2 = 1.2 %
  water: {rho0: 1000.0, mu: 1.0e-3, c0: 50.0}
  # the paper's air at 1/20 of water; c0_air from u_max as in dam_break_obstacle_air:
  # u_max sqrt((rho_w / rho_air) / eps_air) = 5 sqrt(20 / 0.05) = 100 m/s (eps_air = 5 %)
  # Real air (1/1000): phases.air.{rho0: 1, c0: 707.1, gamma: 1.4} with physics.shifting: {}
  # (sph/shifting.py) and open_boundaries.2.density: zero_gradient (a frozen outflow buffer in
  # tension draws air in); the rows of validation/benchmarks/air_robustness.py, docs/findings/stepped_spillway.md
  air: {rho0: 50.0, mu: 1.8e-5, c0: 100.0}
fluid:
  # One lattice (the box 0..4l x 0..0.25) split by half-planes: the pseudo-bottom through the
  # step edges, y = 0.2 - x tan(15 deg), and the water surface d above it. Points inside the
  # steps (closer than r0/2 to a wall) are not placed. Normals point into the kept side.
  # 1. the step cavities, below the pseudo-bottom, water at rest
  - phase: water
    lo: [0.0, 0.0]
    hi: [0.7464101615, 0.25]
    clip:
      - {point: [0.0, 0.2], normal: [-0.2588190451, -0.9659258263]}
  # 2. the layer between the pseudo-bottom and the surface (vertical depth d / cos 15 deg =
  #    0.01631 m), at the inflow's mean speed 4.555 m/s along the slope
  - phase: water
    lo: [0.0, 0.0]
    hi: [0.7464101615, 0.25]
    clip:
      - {point: [0.0, 0.2], normal: [0.2588190451, 0.9659258263]}
      - {point: [0.0, 0.2163098879], normal: [-0.2588190451, -0.9659258263]}
    velocity: {profile: uniform, value: [4.3998171406, -1.1789274497]}
  # 3. air above it up to the lid, 0.03 m normal to the slope (15 rows at r0 = 2 mm), at half the
  #    water's surface speed (the mean of a Couette layer between the water and the lid)
  - phase: air
    lo: [0.0, 0.0]
    hi: [0.7464101615, 0.25]
    clip:
      - {point: [0.0, 0.2163098879], normal: [0.2588190451, 0.9659258263]}
      - {point: [0.0, 0.2473681733], normal: [-0.2588190451, -0.9659258263]}
    velocity: {profile: uniform, value: [2.4355016, -0.6525811]}
  # 4-5. the tail (x = 4 l to the domain's end; what lies in the outflow buffer becomes the
  #    buffer): water 0.01631 m deep and four rows of air above, at 4.555 m/s along x
  - phase: water
    lo: [0.7464101615, 0.0]
    hi: [1.0714101615, 0.05]
    clip:
      - {point: [0.0, 0.0163098879], normal: [0.0, -1.0]}
    velocity: {profile: uniform, value: [4.5550258838, 0.0]}
  - phase: air
    lo: [0.7464101615, 0.0]
    hi: [1.0714101615, 0.05]
    clip:
      - {point: [0.0, 0.0163098879], normal: [0.0, 1.0]}
      - {point: [0.0, 0.0473681733], normal: [0.0, -1.0]}
    velocity: {profile: uniform, value: [2.5214154, 0.0]}
open_boundaries:
  # water: the line normal to the pseudo-bottom through the top step edge, crossed along the
  # slope (cos 15, -sin 15); s = distance from the pseudo-bottom. The twin's law of the wall,
  # u+ = ln(9.8 y+)/0.41 (B = ln(9.8)/0.41 = 5.567), its viscous sublayer (y+ < 11, 55 um) is
  # far below one spacing
  - {type: inflow, point: [0.0, 0.2], normal: [0.9659258263, -0.2588190451], width: 0.0157541419,
     depth: 0.0157541419, phase: water,
     velocity: {profile: log_law, u_star: 0.2, depth: 0.0157541419, bed: 0.0, kappa: 0.41, B: 5.5667863065}}
  # air: the gap between the water inflow and the lid, at half the water's surface speed, so the
  # air the flow carries off at the outlet is renewed (without it the chute is bare after one pass)
  - {type: inflow, point: [0.0040774720, 0.2152173325], normal: [0.9659258263, -0.2588190451], width: 0.03,
     depth: 0.03, phase: air, velocity: {profile: uniform, value: [2.5214154, 0.0]}}
  # one outflow over the whole height at the twin's outlet: water and air leave through it (its
  # buffer's density frozen at the crossing, the default; zero_gradient for real air, above)
  - {type: outflow, point: [1.0464101615, 0.0], normal: [1.0, 0.0], width: 0.05}
gravity: {magnitude: 9.81}
walls:
  treatment: wall_layer
  # the step edges are convex: the support face by face and no wall layer past an edge, so the
  # flow separates from each edge and skims over the cavity (as the jet in dam_break_obstacle)
  corners: exact
  geometry:
    # fluid on the left: the approach under the inflow buffers (along the pseudo-bottom,
    # 0.04 m), riser 1 below the top step edge, then tread, riser, ... and the floor to the
    # outlet, where it drops: what moves down in the outflow buffer (frozen velocities) meets no wall
    - type: polyline
      points: [[-0.0386370331, 0.2103527618], [0.0, 0.2], [0.0, 0.15], [0.1866025404, 0.15],
               [0.1866025404, 0.1], [0.3732050808, 0.1], [0.3732050808, 0.05], [0.5598076211, 0.05],
               [0.5598076211, 0.0], [1.0464101615, 0.0], [1.0464101615, -0.01]]
    # the lid: parallel to the pseudo-bottom d + 0.03 m above it (level over the tail), from the
    # outlet back to behind the inflow buffers, fluid below: a closed air layer. It rises at the
    # outlet, so that what moves up in the outflow buffer (frozen velocities) meets no wall.
    # Too low for long runs (the steps' friction thickens the stream until the water reaches it);
    # what a higher lid did: docs/findings/stepped_spillway.md
    - type: polyline
      points: [[1.0464101615, 0.1], [1.0464101615, 0.0473681733], [0.7464101615, 0.0473681733],
               [-0.0267949897, 0.2545478691]]
physics:
  les: {model: smagorinsky, C_S: 0.01}          # as the dam-break scenes
  density_diffusion: {delta: 0.1, hydrostatic: true}
  # the interface pressure term (Colagrossi & Landrini 2003), as the two-phase scenes
  pressure_gradient: interface
  # not the dam breaks' density floor: the stream over a step cavity lowers the pressure there
  # below the surface's, so a gauge-pressure WCSPH goes into tension: with the floor (rho >= rho_0,
  # p >= 0) voids open through the water, without it tension makes filaments (tensile instability;
  # docs/findings/stepped_spillway.md). A background pressure keeps
  # both phases in compression (sph/eos.py); it needs a region without a free surface: hence the
  # closed air layer under the lid (p_b = 10 kPa ~ rho_w U^2 / 2 at U = 4.5 m/s)
  density_floor: false
  background_pressure: 10000.0
time:
  end: 1.0
  output_interval: 0.05
