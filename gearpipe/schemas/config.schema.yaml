$schema: "https://json-schema.org/draft/2020-12/schema"
title: gearpipe workflow configuration
description: >
  Studies of the NLTV gear-pair model (MODEL.md). Checked once by the Snakefile with
  snakemake.utils.validate and by the gearpipe CLI; unknown keys are errors.
type: object
additionalProperties: false
required: [baseline, studies]

$defs:
  number:
    type: number
  parameter_name:
    type: string
    pattern: "^(Tp|xi|eta|(lpa|lga|ka|ea|phip|phig|phik|phie)_[1-9][0-9]*)$"
  parameters:
    type: object
    description: Case parameters by name (Tp, xi, eta, and harmonic terms such as ka_1, phik_1).
    propertyNames: {$ref: "#/$defs/parameter_name"}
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
      locate_kinks: {type: boolean}
      on_divergence: {enum: [error, mark]}

properties:
  baseline:
    $ref: "#/$defs/parameters"
    required: [Tp, xi, eta]
  grid: {$ref: "#/$defs/grid"}
  solver: {$ref: "#/$defs/solver"}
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
        model: {enum: [harmonic]}
        vary:
          type: object
          minProperties: 1
          propertyNames: {$ref: "#/$defs/parameter_name"}
          additionalProperties:
            type: array
            minItems: 1
            items: {$ref: "#/$defs/number"}
        tie:
          type: object
          description: Parameters set equal to another parameter of the same case, e.g. {lga_1 lpa_1}.
          propertyNames: {$ref: "#/$defs/parameter_name"}
          additionalProperties: {$ref: "#/$defs/parameter_name"}
        grid: {$ref: "#/$defs/grid"}
        solver: {$ref: "#/$defs/solver"}
  details:
    type: object
    description: Steady-state details (time history, phase plane, Poincaré map, spectrum) by name.
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [study, case, omega]
      properties:
        study: {type: string}
        case: {$ref: "#/$defs/parameters"}
        direction: {enum: [up, down, ltv]}
        omega:
          type: array
          minItems: 1
          items: {$ref: "#/$defs/number"}
