# Default profile: what `snakemake validate` runs (meaningful resolutions,
# meant to finish in under about 45 minutes on 2 cores).
# Profiles: config/smoke.yaml (CI, minutes), config/paper.yaml (the paper's
# particle counts). Pass one with --configfile; it replaces the keys it sets.
# Schema: workflow/schemas/config.schema.yaml.
#
# Every threshold names its source. "project choice" means no published
# tolerance exists for this comparison; the reason is given.
profile: default
results: results/default
report_dir: reports/html
pdf: reports/validation.pdf
sph_command: sph
fail_on_solver_error: false

benchmarks:
  laminar_channel:
    enabled: true
    title: "Laminar open channel on a 15 degree slope"
    description: >
      Paper case 1: half plane Poiseuille flow of depth H down a slope,
      u(y) = (g sin(theta)/nu)(H y - y^2/2), v = 0, hydrostatic p.
    parameters: {depth: 0.02, nu: 5.0e-3, slope_deg: 15.0, g: 9.81, rho0: 1000.0}
    sph:
      scene: laminar_channel
      set: {time.end: 0.4, time.output_interval: 0.02}
      spacings: [0.002, 0.00125, 0.0008]
    foam:
      case: laminar_channel
      # the twin's defaults are this fluid; set here too so the profile says what it runs:
      # gx = g sin(15 deg), gy = -g cos(15 deg)
      set: {H: 0.02, nu: 5.0e-3, gx: 2.539, gy: -9.476, nx: 4, endTime: 0.4, writeInterval: 0.02}
      resolutions:
        - {dx: 0.002, set: {ny: 10}}
        - {dx: 0.001, set: {ny: 20}}
        - {dx: 0.0005, set: {ny: 40}}
    grid: {x: [0.0, 0.04, 8], y: [0.0, 0.02, 20]}
    # linear: near the bed u grows linearly from 0, which Shepard alone biases
    normalisation: linear
    statistics: {start: 0.3, interval: 0.0}
    snapshot_times: [0.4]
    metrics:
      - name: u_profile_rel_l2
        kind: laminar_u_profile
        threshold: 0.05
        source: >
          project choice: method.md notes the discrete viscous sum at h = 1.3 r0
          gives ~96% of nu laplacian(v) (profile ~4% fast) unless corrected; 5% allows that
      - name: v_max_over_u_max
        kind: laminar_v_max
        threshold: 0.02
        source: "project choice: v = 0 analytically; 2% of u_max is weakly-compressible noise level"
      - name: p_hydrostatic_rel_l2
        kind: hydrostatic_p
        threshold: 0.05
        source: "project choice: WCSPH pressure noise of a few per cent of rho0 g H (paper plots p/(rho0 g H))"
      - name: mass_drift
        kind: mass_drift
        threshold: 1.0e-6
        source: "SPH particles carry constant mass; VOF conserves alpha to solver tolerance"
    trade_metric: u_profile_rel_l2

  open_channel:
    enabled: true
    title: "Laminar open channel with inflow and outflow"
    description: >
      The fluid of laminar_channel (H = 0.02 m, nu = 5e-3 m2/s, 15 degree slope) over
      L = 0.1 m between an inflow at x = 0, where the analytic profile
      u(y) = (g sin(theta)/nu)(H y - y^2/2) and the depth H are imposed, and an outflow at
      x = L; it starts from the analytic profile and must stay it: profile at x = L/2,
      depth along the channel, flux q = g sin(theta) H^3/(3 nu) in and out, the mass
      ledger, and no voids behind the inlet.
    parameters: {depth: 0.02, nu: 5.0e-3, slope_deg: 15.0, g: 9.81, rho0: 1000.0, L: 0.1}
    sph:
      scene: open_channel
      set: {time.end: 1.0, time.output_interval: 0.05}
      spacings: [0.002, 0.00125, 0.001]
    foam:
      case: open_channel
      # the twin's defaults are this fluid; u0 = 1 starts it from the analytic profile, as the SPH scene
      set: {H: 0.02, L: 0.1, nu: 5.0e-3, gx: 2.539, gy: -9.476, u0: 1, endTime: 1.0, writeInterval: 0.05}
      resolutions:   # dx: the cell height H/ny; cells 2 dy long
        - {dx: 0.002, set: {nx: 25, ny: 10}}
        - {dx: 0.001, set: {nx: 50, ny: 20}}
        - {dx: 0.0005, set: {nx: 100, ny: 40}}
    grid: {x: [0.0, 0.1, 20], y: [0.0, 0.02, 20]}
    normalisation: linear
    # it starts from the steady state: the window only skips the start-up of the buffers
    statistics: {start: 0.3, interval: 0.0}
    snapshot_times: [1.0]
    metrics:
      - name: u_profile_mid_rel_l2
        kind: open_channel_u_profile
        threshold: 0.01
        source: >
          project choice (the lead's target): 1 % relative L2 at x = L/2, i.e. the inflow and
          outflow may not spoil the periodic layer, which the periodic laminar_channel reaches at
          H/10 (its page; docs/findings/laminar_channel.md)
      - name: depth_max_rel_error
        kind: open_channel_depth
        threshold: 0.01
        source: >
          project choice: depth within 1 % of H all along the channel (SPH: highest fluid particle
          + r0/2 per 2 r0 bin, time mean); OpenFOAM: 0 by construction, a rigid slip lid at y = H
      # method fit: the least-squares slope of the SPH ledgers over the window; they rise in steps
      # of one particle's mass (4e-3 kg/m at r0 = 2 mm, 0.4 % of rho0 q over 0.7 s), and the
      # endpoint difference (method endpoints) carries the phase of the last crossings of every row
      - name: flux_in_vs_out
        kind: open_channel_flux
        options: {which: in_vs_out, method: fit}
        threshold: 0.01
        source: >
          project choice: steady flow carries the same flux in and out; 1 % of rho0 q over the window
          (SPH: the mass_in / mass_out ledgers; OpenFOAM: sampled u integrated over y next to inlet and outlet)
      - name: flux_in_vs_analytic
        kind: open_channel_flux
        options: {which: in_vs_analytic, method: fit}
        threshold: 0.01
        source: "project choice: 1 % of rho0 q = rho0 g sin(theta) H^3/(3 nu) = 1.354 kg/(m s)"
      - name: flux_out_vs_analytic
        kind: open_channel_flux
        options: {which: out_vs_analytic, method: fit}
        threshold: 0.01
        source: "project choice: 1 % of rho0 q, as for the inflow"
      - name: mass_balance
        kind: open_channel_mass_balance
        threshold: 1.0e-10
        source: >
          round-off: initial + inflow - outflow - final of run.json's float64 ledger (particle masses
          of 4e-3 kg/m or less, added ~1e4-1e5 times); SPH only, OpenFOAM is incompressible
      - name: number_density_inlet
        kind: open_channel_number_density
        threshold: 0.02
        source: >
          project choice: no voids behind the inlet: the mean sum of W at the fluid particles within
          h of x = 0 within 2 % of that within h of x = L/2; SPH only
    trade_metric: u_profile_mid_rel_l2

  turbulent_channel:
    enabled: true
    title: "Fully developed turbulent open channel, Re_tau ~ 800"
    description: >
      Paper case 2: box 4H x H x H, periodic streamwise and spanwise, wall
      model at the bed; u+(y+) against the log law, RMS intensities against
      Nezu & Nakagawa (1993).
    parameters: {depth: 0.1, nu: 1.0e-6, u_star: 0.008, kappa: 0.41, B: 5.2}
    sph:
      # the lid variant (sph/scenes/turbulent_channel.yaml: free-slip lid, body force, c0 = 2 m/s),
      # the twin's form; H/8 to H/13 for 10 s fit the profile's hour on one thread each, H/20 does not
      # (each run's cost: the report's cost table and results/<profile>/benchmarks; the channel's cost per
      # H/u* at each resolution: docs/findings/solver.md)
      scene: turbulent_channel
      set: {time.end: 10.0, time.output_interval: 0.25}
      spacings: [0.0125, 0.01, 0.0075]
      # the scene's options beside it on the page (issue 12), each at the first spacing (H/8) over
      # the same 10 s, and over the long window (issue 21) the paper's scheme beside the best
      # combination found so far (sph/scenes/turbulent_channel_resolved.yaml); the long runs behind them:
      # docs/findings/turbulent_channel.md
      variants:
        - {name: no_les, label: "Smagorinsky off", set: {physics.les: "null"}}
        - name: layer_remedy
          label: "wall law at r0/2, layer shifting"
          set: {walls.wall_law_height: first_row, physics.shifting: "{region: wall_layer}"}
        - {name: paper_long, label: "the paper's scheme", window: long}
        - name: resolved
          label: "turbulent_channel_resolved (h = 1.8 r0)"
          scene: turbulent_channel_resolved
          window: long
    foam:
      case: turbulent_channel
      set: {endTime: 10.0, writeInterval: 2.5, averageStart: 5.0}
      resolutions:
        - {dx: 0.01, set: {nx: 40, ny: 10, nz: 10}}
        - {dx: 0.0075, set: {nx: 54, ny: 14, nz: 14}}
        - {dx: 0.005, set: {nx: 80, ny: 20, nz: 20}}
      # the twin over the long window, on the coarsest grid (the SPH long runs' neighbour in cost)
      variants:
        - {name: long, label: "LES (pimpleFoam)", resolution: 0, window: long}
    # issue 21: statistics over >= 10 H/u* after 5 H/u* of spin-up (H/u* = 12.5 s) for the variants
    # that say window: long; SPH snapshots every 0.5 s (the bulk's and the budget's samples), the
    # twin's running averages written every H/u* (its halves split at the written time mid-window)
    long_window: {start: 62.5, end: 187.5, output_interval: 0.5, write_interval: 12.5}
    grid: {x: [0.0, 0.4, 60], y: [0.0, 0.1, 20], z: [0.0, 0.1, 20]}
    normalisation: shepard
    statistics: {start: 5.0, interval: 0.25}
    snapshot_times: [10.0]
    metrics:
      - name: u_plus_log_law_rel_l2
        kind: log_law_u_plus
        threshold: 0.1
        options:
          y_plus_min: 30.0
          y_over_h_max: 0.6
          spread:  # scored on this metric: 0.016
            - label: "DNS, Re_tau = 944 (del Alamo et al. 2004)"
              file: turbulent_channel/HoyasJimenez_Channel_Re950.prof
              source: "closed-channel DNS (reference_data README): how far a resolved channel lies from the formula"
        source: >
          project choice: log law kappa = 0.41, B = 5.2; open-channel DNS finds kappa 0.36-0.38
          (Yao, Chen & Hussain 2022), a ~10% spread in u+ over the log layer
      - name: u_rms_rel_l2
        kind: rms_intensity
        threshold: 0.25
        options:
          component: u
          y_over_h: [0.1, 0.6]
          spread:  # scored on this metric: 0.044
            - label: "DNS, Re_tau = 944 (del Alamo et al. 2004)"
              file: turbulent_channel/HoyasJimenez_Channel_Re950.prof
              source: "closed-channel DNS (reference_data README): how far a resolved channel lies from the formula"
        source: >
          Nezu & Nakagawa (1993) u'/u* = 2.30 exp(-y/h) for 0.1 < y/h < 0.6; 25% is project choice
          for LES with unresolved buffer layer (particle spacing ~30 wall units, as in the paper)
      - name: v_rms_rel_l2
        kind: rms_intensity
        threshold: 0.25
        options:
          component: v
          y_over_h: [0.1, 0.6]
          spread:  # scored on this metric: 0.062
            - label: "DNS, Re_tau = 944 (del Alamo et al. 2004)"
              file: turbulent_channel/HoyasJimenez_Channel_Re950.prof
              source: "closed-channel DNS (reference_data README): how far a resolved channel lies from the formula"
        source: "Nezu & Nakagawa (1993) v'/u* = 1.27 exp(-y/h); 25% project choice as for u'"
      - name: w_rms_rel_l2
        kind: rms_intensity
        threshold: 0.25
        options:
          component: w
          y_over_h: [0.1, 0.6]
          spread:  # scored on this metric: 0.062
            - label: "DNS, Re_tau = 944 (del Alamo et al. 2004)"
              file: turbulent_channel/HoyasJimenez_Channel_Re950.prof
              source: "closed-channel DNS (reference_data README): how far a resolved channel lies from the formula"
        source: "Nezu & Nakagawa (1993) w'/u* = 1.63 exp(-y/h); 25% project choice as for u'"
    trade_metric: u_plus_log_law_rel_l2

  dam_break:
    enabled: true
    title: "Dam break (Koshizuka et al. 1995)"
    description: >
      Paper case 3: water column L = 0.146 m wide, 2L high, in a tank 4L long,
      released at t = 0; surge front against the experiment.
    parameters: {L: 0.146, g: 9.81, front_band: 0.02}
    sph:
      scene: dam_break
      set: {time.end: 1.0, time.output_interval: 0.02}  # to 1 s: the outlines run to 0.8 s
      spacings: [0.0146, 0.0097, 0.0073]
    foam:
      case: dam_break
      set: {endTime: 1.0, writeInterval: 0.02}
      resolutions:
        # the SPH scene's closed tank, 0.584 m x 1.0 m: ny = nx/2 + round(0.708/0.584 nx)
        - {dx: 0.0146, set: {nx: 40, ny: 68}}
        - {dx: 0.0097, set: {nx: 60, ny: 103}}
        - {dx: 0.0073, set: {nx: 80, ny: 137}}
    grid: {x: [0.0, 0.584, 146], y: [0.0, 1.0, 250]}  # the whole closed tank: water volume is conserved on it
    normalisation: none
    statistics: {start: 0.0, interval: 0.0}
    snapshot_times: [0.2, 0.4]
    metrics:
      # What the files in validation/reference_data/dam_break/ say (their README and headers):
      #   koshizuka_1995_surge_front_digitised_a.csv: the experiment of Koshizuka, Tamako & Oka
      #     (1995), T = t sqrt(2g/L), Z = x_front/L, 9 rows to T = 3.09, digitised by OpenMPS;
      #   koshizuka_1995_surge_front_digitised_b.dat: the same 9 points digitised by PySPH, whose
      #     header calls them "Koshizuka & Oka (1996) experimental surge front";
      #   koshizuka_oka_1996_MPS_numerical_surge_front.csv: the MPS front of Koshizuka & Oka (1996),
      #     numerical, via OpenMPS, to T = 2.95;
      #   hirt_nichols_1981_SOLAVOF_numerical_surge_front.csv: the SOLA-VOF front (Hirt & Nichols
      #     1981) as replotted by Koshizuka & Oka (1996), numerical, via OpenMPS, to T = 2.77;
      #   martin_moyce_1952_surge_front_n2_2_a{1.125,2.25}in.dat: another experiment of the same
      #     aspect ratio (Martin & Moyce 1952, Fig. 3, columns 1.125 and 2.25 in wide), via PySPH.
      # Every front metric stops at T = 2.7, where the experiment reaches Z = 3 (later a front that
      # runs ahead has reached the far wall at Z = 4), and leaves out T = 0 (Z = 1 for all).
      # Scored on this metric (validation.scoring.compare.reference_scores; the dam-break page lists them):
      # MPS 0.160, SOLA-VOF 0.179; digitisation b 0.005; Martin & Moyce 0.051 (2.25 in), 0.076
      # (1.125 in). The two published methods agree with each other to 0.02 (SOLA-VOF against
      # MPS at the MPS times 0.020, MPS against SOLA-VOF at its times 0.019, 0 < T <= 2.7).
      - name: front_vs_experiment_rel_rms
        kind: front_vs_experiment
        threshold: 0.16
        options:
          reference: dam_break/koshizuka_1995_surge_front_digitised_a.csv
          T_max: 2.7
          spread:
            - label: "second digitisation (PySPH)"
              file: dam_break/koshizuka_1995_surge_front_digitised_b.dat
              source: "the same experiment digitised independently (reference_data README)"
            - label: "Martin & Moyce (1952), a = 2.25 in"
              file: dam_break/martin_moyce_1952_surge_front_n2_2_a2.25in.dat
              source: "another experiment, same aspect ratio n^2 = 2 (Phil. Trans. A 244, Fig. 3)"
            - label: "Martin & Moyce (1952), a = 1.125 in"
              file: dam_break/martin_moyce_1952_surge_front_n2_2_a1.125in.dat
              source: "another experiment, same aspect ratio n^2 = 2 (Phil. Trans. A 244, Fig. 3)"
          peers:
            - label: "MPS (Koshizuka & Oka 1996)"
              file: dam_break/koshizuka_oka_1996_MPS_numerical_surge_front.csv
              source: "Nucl. Sci. Eng. 123, 421-434, via OpenMPS"
            - label: "SOLA-VOF (Hirt & Nichols 1981)"
              file: dam_break/hirt_nichols_1981_SOLAVOF_numerical_surge_front.csv
              source: "as replotted by Koshizuka & Oka (1996), via OpenMPS"
        source: >
          what the published methods reach: 0.16 is the MPS front of Koshizuka & Oka (1996) on this
          metric (SOLA-VOF 0.179), both computed from the shipped curves; the experimental scatter
          bounds it from below: Martin & Moyce (1952) score 0.051-0.076 against this experiment, its
          second digitisation 0.005, so a model error under ~0.08 is within experiment-to-experiment scatter
      - name: front_vs_openfoam_rel_rms
        kind: front_vs_foam
        threshold: 0.02
        options: {T_max: 2.7}
        source: >
          what two published methods of the same instant release reach against each other: the MPS
          and SOLA-VOF fronts of Koshizuka & Oka (1996) differ by 0.019 on this metric (0 < T <= 2.7)
      - name: surface_distance_vs_openfoam_over_L
        kind: surface_distance_vs_foam
        threshold: 0.1
        options: {times: [0.2, 0.4]}
        source: "project choice: mean SPH-VOF interface distance under 10% of L"
      - name: mass_drift
        kind: mass_drift
        threshold: 0.01
        source: "project choice, 1%: SPH mass is exact by construction; for OpenFOAM this is the case's own sum of alpha.water * cell volume (validation.foam.read.water_volume), the solver's conservation"
    trade_metric: front_vs_experiment_rel_rms

  dam_break_obstacle:
    enabled: true
    title: "Dam break with an obstacle (interFoam damBreak geometry)"
    description: >
      Paper case 4: tank 0.584 x 0.584 m, water 0.1461 x 0.292 m, obstacle
      x = 0.292 ... 0.316 m, 0.048 m high; no experimental series, compared with
      the interFoam twin.
    parameters: {L: 0.146, g: 9.81, front_band: 0.02}
    sph:
      scene: dam_break_obstacle
      set: {time.end: 1.0, time.output_interval: 0.02}  # to 1 s: the outlines run to 0.8 s
      spacings: [0.0146, 0.0097, 0.0073]
    foam:
      case: dam_break_obstacle
      set: {endTime: 1.0, writeInterval: 0.02}
      resolutions:
        - {dx: 0.0127, set: {nx: 46, ny: 50}}
        - {dx: 0.0085, set: {nx: 69, ny: 75}}
        - {dx: 0.00635, set: {nx: 92, ny: 100}}
    grid: {x: [0.0, 0.584, 146], y: [0.0, 0.584, 146]}
    normalisation: none
    statistics: {start: 0.0, interval: 0.0}
    snapshot_times: [0.2, 0.3, 0.4]
    metrics:
      - name: surface_distance_vs_openfoam_over_L
        kind: surface_distance_vs_foam
        threshold: 0.1
        options: {times: [0.2, 0.3]}
        source: "paper: single phase agrees with the experiment until ~0.3 s; 10% of L is project choice"
      - name: mass_drift
        kind: mass_drift
        threshold: 0.01
        source: "project choice, 1%: SPH mass is exact by construction; for OpenFOAM this is the case's own sum of alpha.water * cell volume (validation.foam.read.water_volume), the solver's conservation"
    trade_metric: surface_distance_vs_openfoam_over_L

  stepped_spillway:
    enabled: true
    title: "Stepped spillway, skimming flow (Yasuda et al. 2004)"
    description: >
      Paper case 5: 15 degree slope, 4 steps, log-law inflow (u* = 0.2 m/s),
      water and air (1/20) under a lid, inflow and outflow buffers. Both solvers start
      with the step cavities full of water at rest (the skimming state); no tabulated
      profiles exist, the interFoam twin is the reference. Compared over the window
      t >= statistics.start: the time-mean surface, the velocity normal to the
      pseudo-bottom at the step edges, the cavities' recirculation and air, the flux
      balance (validation/benchmarks/stepped_spillway.py).
    parameters: {L: 0.05, g: 9.81}
    sph:
      scene: stepped_spillway
      # Issue 9 asks for 8 particles across the inflow depth d = 0.01575 m (2 mm); c0_air = 100 m/s
      # sets dt, and 2.5 s at 2 mm is hours on one thread (docs/findings/stepped_spillway.md), beyond
      # the profile's hour: here 2.6 and 3.9 across (6, 4 mm); the 2 mm run is the paper profile's
      # (config/paper.yaml).
      # 2.5 s: the statistics window from 1.0 s is 6.4 passes of 0.236 s; whether it is steady, and
      # how well a 2.5 s run knows its flux balance: docs/findings/stepped_spillway.md (issue 25 item 6)
      set: {time.end: 2.5, time.output_interval: 0.05}
      spacings: [0.006, 0.004]
    foam:
      case: stepped_spillway
      # waterCavities 1: the cavities start full of water, as the SPH scene (from an empty chute the
      # twin's cavities stay 61-95 % air over 0.5-1 s at 6 mm: a jet over air, not skimming flow)
      set: {waterCavities: 1, endTime: 2.5, writeInterval: 0.05}
      resolutions:
        - {dx: 0.012, set: {nx: 104, ny: 25}}
        - {dx: 0.008, set: {nx: 156, ny: 38}}
        - {dx: 0.006, set: {nx: 208, ny: 50}}
      # issue 9: the twin with the SPH scene's sub-filter model (Smagorinsky, C_S = 0.01), beside the
      # RANS twin on the page (foam_cases/stepped_spillway/constant/turbulenceProperties)
      variants:
        - {name: les, label: "LES, Smagorinsky C_S = 0.01", set: {turbulence: LES}}
    # 4 mm cells: 4-9 grid points across the stream (d = 16-35 mm)
    grid: {x: [0.0, 1.044, 261], y: [0.0, 0.3, 75]}
    normalisation: shepard
    statistics: {start: 1.0, interval: 0.05}
    snapshot_times: [1.0, 2.5]
    metrics:
      - name: surface_vs_openfoam_over_L
        kind: spillway_surface_vs_foam
        threshold: 0.2
        source: >
          project choice: no measured profiles (reference_data README); 20 % of the step height
          L = 0.05 m, time-mean surfaces along the chute and tail
      - name: edge_velocity_vs_openfoam
        kind: spillway_edge_velocity_vs_foam
        threshold: 0.2
        source: >
          project choice: time-mean velocity along the pseudo-bottom at step edges 1-4, relative L2
          over the twin's water; 20 % (the twin is RANS k-omega SST on 6 mm cells, 3-6 across the stream)
      - name: flux_in_vs_out
        kind: spillway_flux_balance
        threshold: 0.01
        source: >
          issue 9: flux in = flux out within 1 % over the statistics window; with its noise (the scatter of
          the water held over the run's 5-pass windows, validation/benchmarks/stepped_spillway.py): within 2 of them of
          the threshold it is neither pass nor fail (issue 25 item 6)
      # the steady window from the run's own noise (validation.benchmarks.stepped_spillway.steady_window): issue 9's
      # hard 1 % for every 5-pass window was decided by round-off (docs/findings/stepped_spillway.md)
      - name: steady_passes
        kind: spillway_steady_passes
        threshold: 5.0
        sense: min
        source: >
          issue 9: statistics over at least 5 passes of steady flow; scored since issue 23 (was reported
          only): passes from the first t after which no 5-pass window is out of balance (over 1 % by more
          than 3 of its own standard deviations, issue 25 item 6) to the run's end; its noise: how far one
          standard deviation moves that start
      - name: mass_residual
        kind: spillway_mass_residual
        threshold: 1.0e-12
        source: "issue 9: initial + in - out - final = 0 to round-off, water and air separately (run.json)"
    trade_metric: surface_vs_openfoam_over_L

# Dam-break study (issue 5; workflow/rules/dam_break.smk): the three wall treatments,
# outlines at 0.1 ... 0.8 s beside the VOF contour and the trapped air at L/40 (the obstacle
# cases at L/20: the air case has twice the particles and c0_air = 2 c0_water), and the full
# stability table at L/20 (one thread, each row capped at stability_max_wall seconds of wall
# time; what each row and job cost: the study page and results/<profile>/benchmarks/dam_break_study).
dam_break_study:
  enabled: true
  spacing: 0.00365
  obstacle_spacing: 0.0073
  stability_spacing: 0.0073
  stability_rows: full
  stability_max_wall: 300.0
  # the release by a lifted gate (issue 10 item 3): laboratory gates move at 0.2-2.5 m/s
  # (Ye et al. 2021, J. Mar. Sci. Eng. 9(1), 67); at L/40
  gate_spacing: 0.00365
  gate_speeds: [0.75, 1.5, 3.0, 6.0]
  t_end: 1.0
