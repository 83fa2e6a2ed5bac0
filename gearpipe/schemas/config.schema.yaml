$schema: "https://json-schema.org/draft/2020-12/schema"
title: gearpipe workflow configuration
description: >
  Studies of the NLTV gear-pair model (docs/model.md). Checked once by the Snakefile with
  snakemake.utils.validate and by the gearpipe CLI; unknown keys are errors.
type: object
additionalProperties: false
required: [baseline, studies]

$defs:
  number:
    type: number
  parameter_name:
    type: string
    description: A case parameter; coast.<key> names a key of the coast block.
    pattern: "^(Tp|xi|eta|(coast\\.)?(lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*|coast\\.(lpm|lgm|km))$"
  vary_name:
    type: string
    description: >
      A case parameter (harmonic studies; coast.<key> names a key of the coast block), or for
      exact-model studies load_case, mesh or damping_ratio (the mesh damping ratio ζ; ξ = ζ/(1+η)).
    pattern: "^(Tp|xi|eta|load_case|mesh|damping_ratio|(coast\\.)?(lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*|coast\\.(lpm|lgm|km))$"
  axis:
    type: object
    additionalProperties: false
    required: [point, direction]
    properties:
      point: {type: array, items: {$ref: "#/$defs/number"}, minItems: 3, maxItems: 3}
      direction: {type: array, items: {$ref: "#/$defs/number"}, minItems: 3, maxItems: 3}
  parameters:
    type: object
    description: Case parameters by name (Tp, xi, eta, and harmonic terms such as ka_1, phik_1).
    propertyNames: {pattern: "^(Tp|xi|eta|coast|(lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*)$"}
    properties:
      coast: {$ref: "#/$defs/coast_parameters"}
    additionalProperties: {$ref: "#/$defs/number"}
  coast_parameters:
    type: object
    description: >
      Coast-flank mesh parameters (docs/model.md §4a), used in back-side contact: harmonic terms
      as on the drive flank (a term left out takes the drive-flank value) and the means lpm, lgm,
      km of λp~, λg~, k~ (default 1), all scaled by the drive flank's means.
    propertyNames: {pattern: "^((lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*|lpm|lgm|km)$"}
    additionalProperties: {$ref: "#/$defs/number"}
  grid:
    type: object
    description: Frequency grid ω~ = start, start + step, ..., stop.
    additionalProperties: false
    properties:
      start: {$ref: "#/$defs/number"}
      stop: {$ref: "#/$defs/number"}
      step: {$ref: "#/$defs/number"}
  solver:
    type: object
    description: Integrator and classification settings (gearpipe.sweep.SolverOptions).
    additionalProperties: false
    properties:
      steps_per_period: {type: integer}
      transient_periods: {type: integer}
      record_periods: {type: integer}
      max_period: {type: integer}
      period_tol: {$ref: "#/$defs/number"}
      divergence_limit: {$ref: "#/$defs/number"}
      max_growth: {$ref: "#/$defs/number"}
      lyapunov_tol: {$ref: "#/$defs/number"}
      stability: {type: boolean}
      locate_kinks: {type: boolean}
      on_divergence: {enum: [error, mark]}

properties:
  baseline:
    $ref: "#/$defs/parameters"
    required: [Tp, xi, eta]
  grid: {$ref: "#/$defs/grid"}
  solver: {$ref: "#/$defs/solver"}
  exact:
    type: object
    description: Gear pair and contact-analysis load cases of the exact-model studies.
    additionalProperties: false
    required: [gear_pair, load_cases]
    properties:
      gear_pair:
        type: object
        additionalProperties: false
        required: [pinion_teeth, gear_teeth, pinion_inertia, gear_inertia, backlash, damping_ratio, pinion_axis, gear_axis]
        properties:
          pinion_teeth: {type: integer, minimum: 1}
          gear_teeth: {type: integer, minimum: 1}
          pinion_inertia: {type: number, exclusiveMinimum: 0}
          gear_inertia: {type: number, exclusiveMinimum: 0}
          backlash: {type: number, exclusiveMinimum: 0}
          damping_ratio: {type: number, minimum: 0, description: "mesh damping ratio ζ = c_m/(2 sqrt(k_mm m_em)); ξ = ζ/(1+η)"}
          pinion_axis: {$ref: "#/$defs/axis"}
          gear_axis: {$ref: "#/$defs/axis"}
      load_cases:
        type: object
        description: >
          Contact-cell table (CSV or Parquet) of each load case, by name: a file (the drive
          flank), or {drive: file, coast: file} to give the coast flank its own table.
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties:
          oneOf:
            - {type: string}
            - type: object
              additionalProperties: false
              required: [drive]
              properties:
                drive: {type: string}
                coast: {type: string}
  studies:
    type: object
    description: Studies by name; each is the cartesian product of its varied values.
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [vary]
      properties:
        title: {type: string}
        model: {enum: [harmonic, exact]}
        continuation: {type: boolean, description: "Continue the periodic branches of every case (default false)."}
        vary:
          type: object
          minProperties: 1
          propertyNames: {$ref: "#/$defs/vary_name"}
          additionalProperties:
            type: array
            minItems: 1
            items: {type: [number, string]}
        tie:
          type: object
          description: Parameters set equal to another parameter of the same case, e.g. {lga_1 lpa_1}.
          propertyNames: {$ref: "#/$defs/parameter_name"}
          additionalProperties: {$ref: "#/$defs/parameter_name"}
        grid: {$ref: "#/$defs/grid"}
        solver: {$ref: "#/$defs/solver"}
  run_studies:
    type: array
    description: >
      Run only these studies (and the details of them); default all. Snakemake merges a
      --configfile into the default config, so this is how a file of one's own studies runs
      only those.
    minItems: 1
    uniqueItems: true
    items: {type: string}
  details:
    type: object
    description: Steady-state details (time history, phase plane, Poincaré map, spectrum) by name.
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [study, omega]
      properties:
        study: {type: string}
        case:
          type: object
          description: Values that pick one case; without it, a detail for every case of the study.
          propertyNames: {$ref: "#/$defs/vary_name"}
          additionalProperties: {type: [number, string]}
        direction: {enum: [up, down, ltv]}
        omega:
          type: array
          minItems: 1
          items: {$ref: "#/$defs/number"}
