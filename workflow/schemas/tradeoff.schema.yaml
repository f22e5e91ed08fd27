$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://granet.invalid/schemas/tradeoff.schema.yaml"
title: granet speed/accuracy trade-study grid (config/tradeoff.yaml)
description: >
  The study's cases (sample, N), seeds, the reference setting and the contract, and the settings
  compared with it: named settings (an accurate reference, presets of config.yaml, per-sample
  fixes, combinations, convergence checks, reductions) and one knob at a time around paper (vary).
  Every setting is applied to config.yaml as a preset is. Checked with snakemake.utils.validate by
  workflow/rules/tradeoff.smk; granet.study.tradeoff.design.expand_grid adds the semantic checks
  (samples, knob names, presets, stability of the time step).
type: object
additionalProperties: false
required: [thresholds]
properties:
  cases:
    type: object
    description: "sample of config.yaml -> list of N, e.g. {A: [512, 1024, 2048], C: [2048]}"
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/sizes"}
  sample:
    type: string
    description: "the one sample of a grid without cases (the form of granet 0.1), e.g. A"
  sizes:
    $ref: "#/$defs/sizes"
    description: "the N of the one sample of a grid without cases (the form of granet 0.1)"
  seeds:
    description: "number of seeds (0 .. n-1, n >= 2) or an explicit list of >= 2 distinct seeds"
    default: 5
    oneOf:
      - {type: integer, minimum: 2}
      - type: array
        minItems: 2
        uniqueItems: true
        items: {type: integer, minimum: 0}
  reference:
    type: string
    description: "the setting every other is compared with (a named setting, or paper)"
    default: paper
  contract:
    type: object
    description: "tolerance (bound on |bias| in seed SDs) and family-wise confidence"
    additionalProperties: false
    properties:
      tolerance: {type: number, exclusiveMinimum: 0, default: 0.25}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
  thresholds:
    type: object
    description: "f/<F> grid (exact thousandths, must contain 0, 0.5 and 1): ranges and values"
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
  scale_damping_with_stiffness:
    type: boolean
    description: "scale both damping coefficients by sqrt(k_n / k_n,ref) when k_n is varied"
    default: true
  scale_time_step_with_stiffness:
    type: boolean
    description: "divide the time step by sqrt(k_n / k_n,ref) when k_n is varied"
    default: true
  vary:
    type: object
    description: >-
      DEM parameter -> list of values, {values: [...], cases: {...}, sizes: [...]}, or a list of
      such groups; one knob at a time around paper
    default: {}
    additionalProperties:
      oneOf:
        - {type: array, minItems: 1, items: {type: [number, boolean, string]}}
        - {$ref: "#/$defs/value_group"}
        - {type: array, minItems: 1, items: {$ref: "#/$defs/value_group"}}
  settings:
    type: object
    description: >-
      name -> {overrides: {...}, preset: a preset of config.yaml, kind: combination | convergence
      | reduction, reference, cases, sizes, seeds}
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        overrides:
          type: object
          description: "DEM parameters (granet.dem.SimulationParameters field names)"
        preset:
          type: string
          description: "the preset of config.yaml the setting starts from (default paper)"
        kind: {type: string, enum: [combination, convergence, reduction]}
        reference:
          type: string
          description: "the setting it is compared with (default: the grid's reference)"
        cases: {$ref: "#/$defs/cases"}
        sizes: {$ref: "#/$defs/sizes"}
        seeds:
          description: >-
            the seeds it is run with: a count n (the grid's first n) or a list of the grid's
            seeds (default: all of the grid's)
          oneOf:
            - {type: integer, minimum: 2}
            - type: array
              minItems: 2
              uniqueItems: true
              items: {type: integer, minimum: 0}
$defs:
  sizes:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 1}
  cases:
    type: object
    description: "sample -> list of N: the grid's cases the setting is run at"
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/sizes"}
  value_group:
    type: object
    additionalProperties: false
    required: [values]
    properties:
      values: {type: array, minItems: 1, items: {type: [number, boolean, string]}}
      cases: {$ref: "#/$defs/cases"}
      sizes: {$ref: "#/$defs/sizes"}
