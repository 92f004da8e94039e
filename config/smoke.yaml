# Smoke profile (CI): every benchmark, tiny resolutions, a few minutes in all.
#   snakemake validate --cores 2 --configfile config/smoke.yaml
# Keys set here replace those of config/config.yaml; the rest is kept.
profile: smoke
results: results/smoke
report_dir: reports/html/smoke
pdf: reports/validation_smoke.pdf

benchmarks:
  laminar_channel:
    # spin-up decays as exp(-pi^2 nu t / (4 H^2)) = exp(-31 t): by t = 0.25 s to 5e-4
    sph:
      set: {time.end: 0.3, time.output_interval: 0.025}
      spacings: [0.004, 0.0025, 0.002]
    foam:
      set: {endTime: 0.3, writeInterval: 0.025}
      resolutions:
        - {dx: 0.004, set: {ny: 5}}
        - {dx: 0.0025, set: {ny: 8}}
        - {dx: 0.002, set: {ny: 10}}
    statistics: {start: 0.25, interval: 0.0}
    snapshot_times: [0.3]
  open_channel:
    # starts from the steady state; one coarse SPH run (~600 particles, seconds), to 1 s:
    # the flux ledgers step by one particle's mass (4e-3 kg/m at r0 = 2 mm), 0.4 % of
    # rho0 q over the 0.7 s window (1.5 % over 0.2 s)
    sph:
      set: {time.end: 1.0, time.output_interval: 0.05}
      spacings: [0.002]
    foam:
      set: {endTime: 1.0, writeInterval: 0.05}
      resolutions:
        - {dx: 0.004, set: {nx: 12, ny: 5}}
        - {dx: 0.0025, set: {nx: 20, ny: 8}}
        - {dx: 0.002, set: {nx: 25, ny: 10}}
    grid: {x: [0.0, 0.1, 20], y: [0.0, 0.02, 10]}
    statistics: {start: 0.3, interval: 0.0}
    snapshot_times: [1.0]
  turbulent_channel:
    sph:
      # 256, 500 and 864 particles, 204 steps to 0.5 s at the finest (9 s on one busy thread, plus the
      # compile). 0.01666, not 0.0167: the lattice divides H = 0.1 m into 6 rows of 0.016667 m, whose
      # first row at 0.00833 m lies closer than r0/2 = 0.00835 m to the bed and is not placed (nor the
      # lid's): 576 particles in 4 rows, 1.5 r0 off both walls
      set: {time.end: 0.5, time.output_interval: 0.1}
      spacings: [0.025, 0.02, 0.01666]
    foam:
      set: {endTime: 0.5, writeInterval: 0.1, averageStart: 0.2}
      resolutions:
        - {dx: 0.025, set: {nx: 16, ny: 4, nz: 4}}
        - {dx: 0.02, set: {nx: 20, ny: 5, nz: 5}}
        - {dx: 0.0167, set: {nx: 24, ny: 6, nz: 6}}
    grid: {x: [0.0, 0.4, 16], y: [0.0, 0.1, 8], z: [0.0, 0.1, 4]}
    statistics: {start: 0.2, interval: 0.1}
    snapshot_times: [0.5]
    long_window: {start: 0.2, end: 0.5, output_interval: 0.1, write_interval: 0.1}   # the profile's window: the variants' code path, not their length
  dam_break:
    sph:
      set: {time.end: 0.3, time.output_interval: 0.05}
      spacings: [0.0292, 0.0209, 0.0146]
    foam:
      set: {endTime: 0.3, writeInterval: 0.05}
      resolutions:
        - {dx: 0.0292, set: {nx: 20, ny: 34}}   # tank 0.584 m x 1.0 m, as config.yaml
        - {dx: 0.0209, set: {nx: 28, ny: 48}}
        - {dx: 0.0146, set: {nx: 40, ny: 68}}
    grid: {x: [0.0, 0.584, 58], y: [0.0, 1.0, 100]}
    snapshot_times: [0.2]
  dam_break_obstacle:
    sph:
      set: {time.end: 0.3, time.output_interval: 0.05}
      spacings: [0.0292, 0.0209, 0.0146]
    foam:
      set: {endTime: 0.3, writeInterval: 0.05}
      resolutions:
        - {dx: 0.0254, set: {nx: 23, ny: 25}}
        - {dx: 0.0169, set: {nx: 35, ny: 38}}
        - {dx: 0.0127, set: {nx: 46, ny: 50}}
    grid: {x: [0.0, 0.584, 58], y: [0.0, 0.584, 58]}
    snapshot_times: [0.2, 0.3]
  stepped_spillway:
    sph:
      # one coarse run: 6 mm is the coarsest whose buffers fit the scene's domain (3 rows across d;
      # 1,800 particles, 11,010 steps, 18 s); to 0.2 s as the twin, so the statistics window has samples
      set: {time.end: 0.2, time.output_interval: 0.05}
      spacings: [0.006]
    foam:
      set: {waterCavities: 1, endTime: 0.2, writeInterval: 0.05}
      resolutions:
        - {dx: 0.024, set: {nx: 52, ny: 13}}
        - {dx: 0.016, set: {nx: 78, ny: 19}}
        - {dx: 0.012, set: {nx: 104, ny: 25}}
    grid: {x: [0.0, 1.044, 87], y: [0.0, 0.3, 25]}
    statistics: {start: 0.1, interval: 0.05}
    snapshot_times: [0.2]

dam_break_study:
  enabled: true
  spacing: 0.0146
  stability_spacing: 0.0146
  t_end: 0.3
  stability_rows: quick
  stability_max_wall: 30.0
  gate_spacing: 0.0146
  gate_speeds: [1.5]
