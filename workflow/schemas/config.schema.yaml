$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://granet.invalid/schemas/config.schema.yaml"
title: granet study config
description: >
  The study design (samples, sizes, seeds, thresholds), the DEM parameters (dem: base block,
  presets applied on top of it, per-sample overrides) and workflow knobs. Checked with
  snakemake.utils.validate before any job (after granet.study.config.coerce_config_parameters, so
  that a DEM parameter written 1e5, a string in YAML 1.1, is the number the simulation uses);
  granet.study.design.study_design adds the semantic checks.
type: object
additionalProperties: false
required: [dem, samples, sizes, seeds, thresholds]
properties:
  preset:
    type: string
    description: "name of an entry of presets, e.g. paper"
    default: paper
  presets:
    type: object
    description: >-
      preset name -> DEM overrides applied on top of dem: (before each sample's overrides), or
      {overrides, samples, contract}: a preset with the contract the trade study measured
    default: {paper: {}}
    additionalProperties:
      oneOf:
        - $ref: "#/$defs/dem_parameters"
        - $ref: "#/$defs/preset"
  dem:
    $ref: "#/$defs/dem_parameters"
    description: "base DEM parameters (granet.dem.SimulationParameters field names)"
  samples:
    type: object
    description: "sample name -> DEM overrides, e.g. {A: {}, C: {friction: 0.25}}"
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "#/$defs/dem_parameters"}
  sizes:
    type: object
    description: "sample name -> list of N (bulk grains), e.g. {A: [512, 1024, 2048]}"
    minProperties: 1
    additionalProperties:
      type: array
      minItems: 1
      uniqueItems: true
      items: {type: integer, minimum: 1, description: "N, an integer >= 1"}
  seeds:
    description: "number of seeds (0 .. n-1) or an explicit list of distinct seeds >= 0"
    oneOf:
      - {type: integer, minimum: 1}
      - type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
  thresholds:
    type: object
    description: "f/<F> grid in exact thousandths: ranges (inclusive) and extra values (ascending)"
    additionalProperties: false
    properties:
      ranges:
        type: array
        items:
          type: object
          additionalProperties: false
          required: [start, stop, step]
          properties:
            start: {type: number, minimum: 0}
            stop: {type: number, minimum: 0}
            step: {type: number, exclusiveMinimum: 0}
      values:
        type: array
        items: {type: number, minimum: 0}
  workflow:
    type: object
    description: "workflow knobs (job granularity, the packing drawn in Fig. 1)"
    additionalProperties: false
    default: {}
    properties:
      seed_block:
        type: integer
        minimum: 1
        default: 20
        description: "seeds per metric job (block b holds seeds s with s // seed_block == b)"
      threshold_batch_width:
        type: number
        exclusiveMinimum: 0
        default: 1.5
        description: "width in f/<F> of a threshold batch: [0, w], (w, 2w], ..."
      results:
        type: string
        minLength: 1
        default: "results"
        description: >-
          folder of the study's outputs (packings, metrics, dataset, figures, logs), inside the
          project directory: a relative path that stays below it, no control characters (an
          absolute path only with allow_absolute_results)
      allow_absolute_results:
        type: boolean
        default: false
        description: "true: results may be an absolute path, outside the project directory"
      figure_packing:
        description: "the packing drawn in Fig. 1; null: first sample, largest N, first seed"
        oneOf:
          - {type: "null"}
          - type: object
            additionalProperties: false
            required: [sample, size, seed]
            properties:
              sample: {type: string}
              size: {type: integer, minimum: 1}
              seed: {type: integer, minimum: 0}
  studies:
    type: object
    description: >-
      the design file of each sub-study, relative to the working directory (granet.study.config.
      STUDY_FILE_DEFAULTS); e.g. --config studies='{percolation: config/percolation-large.yaml}'
    additionalProperties: false
    default: {}
    properties:
      calibration: {type: string, minLength: 1, default: "config/calibration.yaml"}
      percolation: {type: string, minLength: 1, default: "config/percolation.yaml"}
      tradeoff: {type: string, minLength: 1, default: "config/tradeoff.yaml"}
  limits:
    type: object
    description: >
      size limits (granet.limits), checked by granet.study.design.study_design before anything is
      generated; raise them for a big machine. Optional: absent keys take their defaults.
    additionalProperties: false
    properties:
      max_grains:
        type: integer
        minimum: 1
        default: 1000000
        description: "the largest N in sizes (bulk grains of one packing)"
      max_seeds:
        type: integer
        minimum: 1
        default: 10000
        description: "the most seeds (the count, or the length of the list)"
      max_thresholds:
        type: integer
        minimum: 1
        default: 10000
        description: "the most thresholds f/<F> in the grid (ranges and values, repeats counted)"
      max_jobs:
        type: integer
        minimum: 1
        default: 100000
        description: "the most jobs: simulations plus metric jobs (sizes x seed blocks x batches)"
$defs:
  preset:
    type: object
    description: >-
      a preset with a stated contract: overrides (on top of dem:), samples (sample -> overrides on
      top of those, a measured per-sample fix), contract (what the trade study measured; a study
      running a sample or N the contract does not verify is refused)
    additionalProperties: false
    required: [overrides]
    properties:
      overrides: {$ref: "#/$defs/dem_parameters"}
      samples:
        type: object
        description: "sample -> DEM overrides of the preset for that sample only"
        additionalProperties: {$ref: "#/$defs/dem_parameters"}
      contract: {$ref: "#/$defs/contract"}
  contract:
    type: object
    description: >-
      the preset's measured contract (granet.study.config.PresetContract): every headline bias
      within tolerance seed SDs of the reference, or its confidence interval holding 0, at the
      verified samples and sizes
    additionalProperties: false
    required: [tolerance, verified]
    properties:
      status:
        type: string
        enum: [measured, placeholder]
        default: measured
        description: "placeholder: the numbers are not measurements yet"
      reference: {type: string, description: "the trade study's reference setting, e.g. accurate"}
      tolerance: {type: number, exclusiveMinimum: 0, description: "bound on |bias| in seed SDs"}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
      seeds: {type: integer, minimum: 2, description: "seeds per point of the preset"}
      reference_seeds:
        type: integer
        minimum: 2
        description: "seeds per point of the reference (default: seeds)"
      source: {type: string, description: "where the numbers come from"}
      verified:
        type: object
        description: "sample -> the N at which the contract was verified"
        additionalProperties:
          type: array
          minItems: 1
          uniqueItems: true
          items: {type: integer, minimum: 1}
      refused:
        type: object
        description: "sample -> its worst measured headline bias (the contract does not hold)"
        additionalProperties:
          type: object
          additionalProperties: false
          required: [N, quantity, bias, low, high, sd]
          properties:
            N: {type: integer, minimum: 1}
            quantity: {type: string}
            bias: {type: number}
            low: {type: number}
            high: {type: number}
            sd: {type: number}
  dem_parameters:
    type: object
    description: "granet.dem.SimulationParameters fields (units: m, d, tau = sqrt(d/g))"
    additionalProperties: false
    properties:
      diameter_large: {type: number, exclusiveMinimum: 0}
      diameter_small: {type: number, exclusiveMinimum: 0}
      fraction_large: {type: number, minimum: 0, maximum: 1}
      friction: {type: number, minimum: 0}
      normal_stiffness: {type: number, exclusiveMinimum: 0}
      tangential_stiffness_ratio: {type: number, exclusiveMinimum: 0}
      normal_damping: {type: number, minimum: 0}
      tangential_damping: {type: number, minimum: 0}
      damping: {type: string, enum: [absolute, reduced_mass]}
      contact_law: {type: string, enum: [hooke, hertz_mindlin]}
      limit_damping: {type: boolean}
      frictionless_reduction: {type: boolean}
      time_step: {type: number, exclusiveMinimum: 0}
      stability_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      cell: {type: string, enum: [square, circle, periodic]}
      initial_packing_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      initial_speed: {type: number, minimum: 0}
      wall_speed: {type: number, exclusiveMinimum: 0}
      wall_speed_far: {type: number, exclusiveMinimum: 0}
      far_packing_fraction: {type: number, minimum: 0, maximum: 1}
      approach_speed_factor: {type: number, minimum: 1}
      approach_pressure_fraction: {type: number, minimum: 0, exclusiveMaximum: 1}
      strain_rate_far: {type: number, exclusiveMinimum: 0}
      strain_rate: {type: number, exclusiveMinimum: 0}
      wall_motion: {type: string, enum: [together, independent]}
      stopping: {type: string, enum: [servo, threshold]}
      target_pressure: {type: number, exclusiveMinimum: 0}
      pressure_factor: {type: number, exclusiveMinimum: 0}
      pressure_tolerance: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      servo_gain: {type: number, exclusiveMinimum: 0}
      kinetic_energy_tolerance: {type: number, exclusiveMinimum: 0}
      neighbour_skin: {type: number, exclusiveMinimum: 0}
      max_steps: {type: integer, minimum: 1}
      check_interval: {type: integer, minimum: 1}
