$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the validation workflow (config/config.yaml and the
  smoke / paper profiles passed with --configfile).
type: object
required: [profile, results, report_dir, pdf, benchmarks]
properties:
  profile: {type: string, description: "name of the profile (smoke, default, paper)"}
  results: {type: string, description: "folder of all run outputs of this profile"}
  report_dir: {type: string, description: "folder of the HTML report"}
  pdf: {type: string, description: "path of the PDF report"}
  sph_command: {type: string, default: "sph", description: "the solver's CLI; found beside the Python running snakemake if not on PATH"}
  fail_on_solver_error:
    type: boolean
    default: false
    description: "true: a failed or blown-up run fails its rule; false: the report shows it as failed"
  dam_break_study:
    type: object
    description: "the dam-break study page (validation/benchmarks/dam_break.py) and stability table (validation/benchmarks/dam_break_stability.py)"
    required: [enabled]
    additionalProperties: false
    properties:
      enabled: {type: boolean}
      spacing: {type: number, exclusiveMinimum: 0, description: "r0 (m) of the wall-treatment, outline and trapped-air runs"}
      obstacle_spacing: {type: number, exclusiveMinimum: 0, description: "r0 (m) of the two obstacle runs (water only, water + air); default: spacing"}
      stability_spacing: {type: number, exclusiveMinimum: 0, description: "r0 (m) of the stability table's rows"}
      t_end: {type: number, exclusiveMinimum: 0, description: "end time (s) of every study run"}
      stability_rows: {enum: [quick, default, full], description: "stability table rows (validation/benchmarks/dam_break_stability.py): quick (smoke: a few rows to 0.3 s), default (fewer rows, for L/10), full (every row, L/40 included; ~12 min on one thread at L/20)"}
      stability_max_wall: {type: number, exclusiveMinimum: 0, description: "wall-time cap (s) of one stability row; a capped row reads 'too slow'"}
      gate_spacing: {type: number, exclusiveMinimum: 0, description: "r0 (m) of the gate study (validation/benchmarks/dam_break_gate.py): the instant release beside dam_break_gate at each gate speed"}
      gate_speeds: {type: array, items: {type: number, exclusiveMinimum: 0}, description: "gate lifting speeds (m/s) of the gate study; empty: no gate study"}
      air_robustness: {type: boolean, description: "run validation/benchmarks/air_robustness.py's rows (real air at 1/1000: the obstacle case and the stepped spillway at two resolutions and two perturbed starts; hours on one thread) and show them on the study page; default false"}
      air_robustness_t_end: {type: number, exclusiveMinimum: 0, description: "end time (s) of the air_robustness rows (default 1.0, as issue 9 asks)"}
  benchmarks:
    type: object
    propertyNames: {enum: [laminar_channel, open_channel, turbulent_channel, dam_break, dam_break_obstacle, stepped_spillway]}
    additionalProperties: {$ref: "#/$defs/benchmark"}
$defs:
  axis:
    type: array
    description: "[lo, hi, n]: n cell-centred points from lo to hi (m)"
    prefixItems: [{type: number}, {type: number}, {type: integer, minimum: 1}]
    minItems: 3
    maxItems: 3
  window:
    enum: [long]
    description: >
      long: the variant runs to the benchmark's long_window.end (SPH: time.end and, if given,
      time.output_interval; the twin: endTime, averageStart and, if given, writeInterval) and its
      page's statistics are taken over long_window; absent: the profile's window
  settings:
    type: object
    description: "key.path: value overrides passed as --set"
    additionalProperties: {type: [string, number, boolean, array]}
  benchmark:
    type: object
    required: [enabled, title, sph, foam, grid, metrics, trade_metric]
    properties:
      enabled: {type: boolean}
      title: {type: string}
      description: {type: string}
      parameters: {type: object, description: "physical constants the metrics use (SI units)"}
      long_window:
        type: object
        required: [start, end]
        additionalProperties: false
        description: "the statistics window (s) of the variants with window: long, after their spin-up"
        properties:
          start: {type: number, minimum: 0}
          end: {type: number, exclusiveMinimum: 0}
          output_interval: {type: number, exclusiveMinimum: 0, description: "the SPH runs' snapshot interval (s)"}
          write_interval: {type: number, exclusiveMinimum: 0, description: "the twin's writeInterval (s)"}
      sph:
        type: object
        required: [scene, spacings]
        properties:
          scene: {type: string}
          set: {$ref: "#/$defs/settings"}
          spacings:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
            description: "particles.spacing r0 (m) of each resolution, coarse to fine"
          variants:
            type: array
            description: >
              other options of the SPH scene, each run at one spacing (results/<benchmark>/sph/v_<name>)
              and shown beside the resolutions on the benchmark's page where the page has a section
              for them (turbulent_channel); not part of its metrics
            items:
              type: object
              required: [name]
              additionalProperties: false
              properties:
                name: {type: string, pattern: "^[a-z0-9_]+$"}
                label: {type: string}
                scene: {type: string, description: "a built-in scene of its own (default the benchmark's sph.scene)"}
                resolution: {type: integer, description: "index into spacings (default 0, the coarsest)"}
                window: {$ref: "#/$defs/window"}
                set: {$ref: "#/$defs/settings"}
      foam:
        type: object
        required: [case, resolutions]
        properties:
          case: {type: string}
          set: {$ref: "#/$defs/settings"}
          resolutions:
            type: array
            minItems: 1
            items:
              type: object
              required: [dx, set]
              properties:
                dx: {type: number, exclusiveMinimum: 0, description: "characteristic cell size (m)"}
                set: {$ref: "#/$defs/settings"}
          variants:
            type: array
            description: >
              other models of the twin, each run at one resolution (results/<benchmark>/foam/v_<name>)
              and shown beside the twin on the benchmark's page; not part of its metrics
            items:
              type: object
              required: [name]
              additionalProperties: false
              properties:
                name: {type: string, pattern: "^[a-z0-9_]+$"}
                label: {type: string}
                resolution: {type: integer, description: "index into resolutions (default -1, the finest)"}
                window: {$ref: "#/$defs/window"}
                set: {$ref: "#/$defs/settings"}
      grid:
        type: object
        required: [x, y]
        properties:
          x: {$ref: "#/$defs/axis"}
          y: {$ref: "#/$defs/axis"}
          z: {$ref: "#/$defs/axis"}
        additionalProperties: false
      normalisation: {enum: [none, shepard, linear], default: shepard}
      statistics:
        type: object
        properties:
          start: {type: number, minimum: 0, description: "first sample time (s)"}
          interval: {type: number, minimum: 0, description: "least time between samples (s)"}
      snapshot_times: {type: array, items: {type: number}, description: "times (s) shown as particles beside the VOF interface"}
      metrics:
        type: array
        items:
          type: object
          required: [name, kind, threshold, source]
          properties:
            name: {type: string}
            kind:
              enum: [laminar_u_profile, laminar_v_max, hydrostatic_p, log_law_u_plus, rms_intensity,
                     front_vs_experiment, front_vs_foam, surface_distance_vs_foam, mass_drift,
                     open_channel_u_profile, open_channel_depth, open_channel_flux,
                     open_channel_mass_balance, open_channel_number_density,
                     spillway_surface_vs_foam, spillway_edge_velocity_vs_foam, spillway_flux_balance,
                     spillway_steady_passes, spillway_mass_residual]
            threshold: {type: [number, "null"]}
            sense: {enum: [max, min], default: max}
            source: {type: string, description: "where the threshold comes from"}
            options: {type: object}
      trade_metric: {type: string, description: "the model-error metric of the model_error figure; what it looks at (profile, front, surface) is the solution whose discretisation error the trade plot shows against cost"}
