$schema: "https://json-schema.org/draft/2020-12/schema"
$id: "https://granet.invalid/schemas/tradeoff.schema.yaml"
title: granet speed/accuracy trade-study grid (config/tradeoff.yaml)
description: >
  One sample at a few sizes and seeds, the reference (the paper's settings of config.yaml, preset
  paper) and the settings compared with it: one knob at a time (vary) and named settings
  (combinations, reductions). Checked with snakemake.utils.validate by workflow/rules/tradeoff.smk;
  granet.study.tradeoff.grid.expand_grid adds the semantic checks (knob names, stability of the time step).
type: object
additionalProperties: false
required: [sizes, thresholds]
properties:
  sample:
    type: string
    description: "the sample of config.yaml the study varies, e.g. A"
    default: A
  sizes:
    type: array
    description: "N (bulk grains) of every setting unless it lists its own sizes, e.g. [512, 1024]"
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 1}
  seeds:
    description: "number of seeds (0 .. n-1, n >= 2) or an explicit list of >= 2 distinct seeds"
    default: 5
    oneOf:
      - {type: integer, minimum: 2}
      - type: array
        minItems: 2
        uniqueItems: true
        items: {type: integer, minimum: 0}
  thresholds:
    type: object
    description: "f/<F> grid (exact thousandths, must contain 0): ranges (inclusive) and values"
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
      DEM parameter -> list of values, {values: [...], sizes: [...]}, or a list of such groups;
      one knob at a time
    default: {}
    additionalProperties:
      oneOf:
        - {type: array, minItems: 1, items: {type: [number, boolean, string]}}
        - {$ref: "#/$defs/value_group"}
        - {type: array, minItems: 1, items: {$ref: "#/$defs/value_group"}}
  settings:
    type: object
    description: "name -> {overrides: {...}, kind: combination | reduction, reference, sizes}"
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [overrides]
      properties:
        overrides:
          type: object
          minProperties: 1
          description: "DEM parameters (granet.dem.SimulationParameters field names)"
        kind: {type: string, enum: [combination, reduction], default: combination}
        reference:
          type: string
          description: "the setting it is compared with (default paper)"
          default: paper
        sizes:
          type: array
          minItems: 1
          uniqueItems: true
          items: {type: integer, minimum: 1}
$defs:
  value_group:
    type: object
    additionalProperties: false
    required: [values]
    properties:
      values: {type: array, minItems: 1, items: {type: [number, boolean, string]}}
      sizes:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
