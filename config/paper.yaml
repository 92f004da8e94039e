# Paper profile: the particle counts of Nakayama & Hisasue (hours, not minutes).
#   snakemake validate --cores N --configfile config/paper.yaml
# turbulent_channel: 112 x 28 x 20 particles in 4H x H x H (r0 = H/28) is the finest level.
profile: paper
results: results/paper
report_dir: reports/html/paper
pdf: reports/validation_paper.pdf

benchmarks:
  laminar_channel:
    sph:
      set: {time.end: 0.5, time.output_interval: 0.02}
      spacings: [0.001, 0.0005, 0.00025]
    foam:
      set: {endTime: 0.5, writeInterval: 0.02}
      resolutions:
        - {dx: 0.001, set: {ny: 20}}
        - {dx: 0.0005, set: {ny: 40}}
        - {dx: 0.00025, set: {ny: 80}}
    statistics: {start: 0.4, interval: 0.0}
    snapshot_times: [0.5]
  open_channel:
    sph:
      set: {time.end: 1.0, time.output_interval: 0.05}
      spacings: [0.001, 0.000667, 0.0005]
    foam:
      set: {endTime: 1.0, writeInterval: 0.05}
      resolutions:
        - {dx: 0.001, set: {nx: 50, ny: 20}}
        - {dx: 0.0005, set: {nx: 100, ny: 40}}
        - {dx: 0.00025, set: {nx: 200, ny: 80}}
    grid: {x: [0.0, 0.1, 40], y: [0.0, 0.02, 40]}
  turbulent_channel:
    # 10 H/u* (125 s) of spin-up, then 10 H/u* of statistics (issue 12 item 4); whether the
    # channel is stationary over it, and its cost per H/u* at H/28 (87,808 particles, the paper's 28
    # rows; a day and more on one thread, the workflow gives it 4): docs/findings/turbulent_channel.md
    # and docs/findings/solver.md
    sph:
      set: {time.end: 250.0, time.output_interval: 1.0}
      spacings: [0.00714, 0.005, 0.003571]
      variants: []   # the default profile's variants at H/14 for 250 s would add days
    foam:
      set: {endTime: 250.0, writeInterval: 5.0, averageStart: 125.0}
      resolutions:
        - {dx: 0.00714, set: {nx: 56, ny: 14, nz: 14}}
        - {dx: 0.005, set: {nx: 80, ny: 20, nz: 20}}
        - {dx: 0.003571, set: {nx: 112, ny: 28, nz: 28}}
    statistics: {start: 125.0, interval: 1.0}
  dam_break:
    sph:
      set: {time.end: 1.0, time.output_interval: 0.02}
      spacings: [0.0073, 0.00487, 0.00365]
    foam:
      set: {endTime: 1.0, writeInterval: 0.02}
      resolutions:
        - {dx: 0.0073, set: {nx: 80, ny: 137}}    # tank 0.584 m x 1.0 m, as config.yaml
        - {dx: 0.00487, set: {nx: 120, ny: 205}}
        - {dx: 0.00365, set: {nx: 160, ny: 274}}
  dam_break_obstacle:
    sph:
      set: {time.end: 1.0, time.output_interval: 0.02}
      spacings: [0.0073, 0.00487, 0.00365]
    foam:
      set: {endTime: 1.0, writeInterval: 0.02}
      resolutions:
        - {dx: 0.00635, set: {nx: 92, ny: 100}}
        - {dx: 0.00423, set: {nx: 138, ny: 150}}
        - {dx: 0.00318, set: {nx: 184, ny: 200}}
  stepped_spillway:
    sph:
      # 2 mm: 8 particles across the inflow depth (issue 9); hours on one thread (docs/findings/stepped_spillway.md)
      set: {time.end: 3.0, time.output_interval: 0.05}
      spacings: [0.004, 0.003, 0.002]
    foam:
      set: {waterCavities: 1, endTime: 3.0, writeInterval: 0.05}
      resolutions:
        - {dx: 0.004, set: {nx: 312, ny: 75}}
        - {dx: 0.003, set: {nx: 416, ny: 100}}
        - {dx: 0.002, set: {nx: 624, ny: 150}}
    statistics: {start: 1.5, interval: 0.05}

dam_break_study:
  enabled: true
  spacing: 0.00365
  obstacle_spacing: 0.00365
  stability_spacing: 0.00365
  stability_rows: full
  stability_max_wall: 1800.0   # real air (c0_air = 338 m/s) at L/40: ~300k steps of 6100 particles
  # real air at 1/1000 robust? (validation/benchmarks/air_robustness.py, issue 9 item 6): 18 rows, ~3 h on one thread
  air_robustness: true
  t_end: 1.0
