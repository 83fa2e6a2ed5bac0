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
  gear_pair:
    type: object
    description: >
      The gear pair of contact tables from one's own TCA program (exact.gear_pair; also the
      JSON of gearpipe condense --pair, checked by this same fragment).
    additionalProperties: false
    required: [pinion_teeth, gear_teeth, pinion_inertia, gear_inertia, backlash, damping_ratio, pinion_axis, gear_axis]
    properties:
      pinion_teeth: {type: integer, minimum: 1, maximum: 1000}
      gear_teeth: {type: integer, minimum: 1, maximum: 1000}
      pinion_inertia: {type: number, exclusiveMinimum: 0, minimum: 1.0e-9, maximum: 1.0e+6, description: "I_p [kg m²] (1e-9 to 1e6)"}
      gear_inertia: {type: number, exclusiveMinimum: 0, minimum: 1.0e-9, maximum: 1.0e+6, description: "I_g [kg m²] (1e-9 to 1e6)"}
      backlash: {type: number, exclusiveMinimum: 0, minimum: 1.0e-7, maximum: 0.01, description: "total backlash 2b [m] (0.1 µm to 10 mm)"}
      damping_ratio: {type: number, minimum: 0, maximum: 10, description: "mesh damping ratio ζ = c_m/(2 sqrt(k_mm m_em)); ξ = ζ/(1+η)"}
      pinion_axis: {$ref: "#/$defs/axis"}
      gear_axis: {$ref: "#/$defs/axis"}
  material:
    type: object
    description: Isotropic elastic material of a member.
    additionalProperties: false
    properties:
      youngs_modulus: {type: number, exclusiveMinimum: 0, description: "Young's modulus E [Pa] (default 206e9)"}
      poisson_ratio: {type: number, minimum: 0, exclusiveMaximum: 0.5, description: "Poisson's ratio ν [-] (default 0.3)"}
  flank_modifications:
    type: object
    description: Flank modifications of one flank [m] (docs/tca.md §1).
    additionalProperties: false
    properties:
      pinion_tip_relief: {type: number, minimum: 0, description: "C_a1 [m]"}
      pinion_tip_relief_length: {type: number, minimum: 0, description: "L_a1 [m] of roll length from the tip"}
      gear_tip_relief: {type: number, minimum: 0, description: "C_a2 [m]"}
      gear_tip_relief_length: {type: number, minimum: 0, description: "L_a2 [m]"}
      pinion_root_relief: {type: number, minimum: 0, description: "[m]"}
      pinion_root_relief_length: {type: number, minimum: 0, description: "[m] from the start of the active profile"}
      gear_root_relief: {type: number, minimum: 0, description: "[m]"}
      gear_root_relief_length: {type: number, minimum: 0, description: "[m]"}
      relief_shape: {enum: [linear, parabolic], description: "shape of the reliefs (default linear)"}
      profile_crowning: {type: number, minimum: 0, description: "C_c [m], both members, at the ends of the active profile"}
      lead_crowning: {type: number, minimum: 0, description: "C_b [m] at the ends of the face"}
      lead_slope: {type: number, description: "helix deviation f_Hβ [m] across the face"}
  tca_gear_pair:
    type: object
    description: >
      A gear pair declared by geometry, for gearpipe's own loaded TCA (docs/tca.md). type
      involute: the standard gear data of a spur or helical pair (table frame: pinion axis z
      through the origin, gear axis z through (a, 0, 0)); type hypoid: a bevel or hypoid pair by
      its axes and mean point, analysed as its virtual cylindrical pair (docs/tca.md §6); type
      face_milled: a spiral bevel or hypoid pair by its ISO 23509 blank, with real face-milled
      flanks (docs/tca.md §8–10, docs/exact.md). Plus the dynamic data the tables do not carry.
    required: [type, pinion_inertia, gear_inertia, backlash, damping_ratio]
    properties:
      type: {enum: [involute, hypoid, face_milled], description: "involute (spur/helical), hypoid (bevel/hypoid, virtual cylindrical pair) or face_milled (bevel/hypoid, real flanks)"}
      pinion_teeth: {type: integer, minimum: 1, maximum: 1000, description: "z1, N_p [-] (at most 1000)"}
      gear_teeth: {type: integer, minimum: 1, maximum: 1000, description: "z2, N_g [-] (at most 1000)"}
      face_width: {type: number, exclusiveMinimum: 0, minimum: 1.0e-4, maximum: 1.0, description: "face width b [m] (0.1 mm to 1 m; default 0.020 involute, 0.040 hypoid)"}
      pinion_shift: {type: number, description: "profile shift x1 [-] (default 0 involute; 0.3 hypoid, of the virtual gear)"}
      gear_shift: {type: number, description: "profile shift x2 [-] (default 0 involute; -0.3 hypoid)"}
      pinion_thickness_modification: {type: number, description: "involute: thickness modification x_sm1 [-] (default 0): the normal tooth thickness at the reference circle is m_n (π/2 + 2 x tan α_n + 2 x_sm), tip and root unchanged (ISO 23509's coefficient; negative for a thickness allowance)"}
      gear_thickness_modification: {type: number, description: "involute: thickness modification x_sm2 [-] (default 0)"}
      addendum_factor: {type: number, exclusiveMinimum: 0, description: "h_a* of the basic rack [-] (default 1)"}
      dedendum_factor: {type: number, exclusiveMinimum: 0, description: "h_f* of the basic rack [-] (default 1.25)"}
      pinion_inertia: {type: number, exclusiveMinimum: 0, minimum: 1.0e-9, maximum: 1.0e+6, description: "I_p [kg m²] (1e-9 to 1e6)"}
      gear_inertia: {type: number, exclusiveMinimum: 0, minimum: 1.0e-9, maximum: 1.0e+6, description: "I_g [kg m²] (1e-9 to 1e6)"}
      backlash: {type: number, exclusiveMinimum: 0, minimum: 1.0e-7, maximum: 0.01, description: "total backlash 2b [m] (0.1 µm to 10 mm, and below half the tooth thickness)"}
      damping_ratio: {type: number, minimum: 0, maximum: 10, description: "mesh damping ratio ζ [-] (0 to 10); ξ = ζ/(1+η)"}
      material: {$ref: "#/$defs/material", description: "material of both members (E [Pa], ν [-])"}
      pinion_material: {$ref: "#/$defs/material", description: "material of the pinion, instead of material"}
      gear_material: {$ref: "#/$defs/material", description: "material of the gear, instead of material"}
      pinion_bore_radius: {type: number, exclusiveMinimum: 0, description: "inner radius of the pinion body [m] (default 0.4 r)"}
      gear_bore_radius: {type: number, exclusiveMinimum: 0, description: "inner radius of the gear body [m] (default 0.4 r)"}
      compliance: {enum: [analytical, fe], description: "model of the tooth on its body: analytical (cantilever and fillet foundation, the default) or fe (plane-strain finite elements of the normal section, cached per tooth form; needs the fe extra), docs/tca.md §2"}
      modifications:
        $ref: "#/$defs/flank_modifications"
        description: >
          Flank modifications of the loaded flank (drive, and coast unless coast_modifications
          is given) as material removed normal to the flank [m]; relief lengths along the path of
          contact [m]. For a hypoid pair, the ease-off of its virtual pair (lead_crowning =
          lengthwise crowning).
      coast_modifications:
        $ref: "#/$defs/flank_modifications"
        description: Flank modifications of the coast flank (default the same as modifications).
      misalignment:
        type: object
        description: Shaft misalignment of the gear relative to the pinion [rad].
        additionalProperties: false
        properties:
          in_plane: {type: number, description: "tilt in the plane of the axes [rad]"}
          out_of_plane: {type: number, description: "tilt out of the plane of the axes [rad]"}
      resolution:
        type: object
        description: Discretisation of the analysis.
        additionalProperties: false
        properties:
          roll_angles: {type: integer, minimum: 2, description: "roll angles per mesh cycle [-] (default 64)"}
          face_cells: {type: integer, minimum: 1, description: "slices across the face width [-] (default 50; face_milled: columns of the flank grids, default 25)"}
          profile_points: {type: integer, minimum: 5, description: "face_milled only: nodes of the flank grids across the depth [-] (default 13)"}
    allOf:
      - if: {properties: {type: {const: face_milled}}}
        then:
          required: [blank]
          properties:
            blank: {$ref: "#/$defs/blank_design"}
            cutter:
              type: object
              description: What the blank leaves open of the gear's face-milling cutter.
              additionalProperties: false
              properties:
                edge_radius: {type: number, minimum: 0, description: "edge radius ρ_f of both blades [m] (default 0)"}
            gear_cutting: {enum: [formate, generated], description: "how the gear is cut: formate (the cutter's surface itself, default) or generated (rolled on a cradle whose crown gear lies on the gear's root plane)"}
            ease_off: {$ref: "#/$defs/ease_off", description: "ease-off of the drive-side pinion flank (and of the coast side unless coast_ease_off) [m]"}
            coast_ease_off: {$ref: "#/$defs/ease_off", description: "ease-off of the coast-side pinion flank [m]"}
            pinion_machine:
              type: object
              description: Sides whose pinion is cut by these cradle-machine settings instead of relieved by an ease-off (docs/tca.md §9).
              additionalProperties: false
              properties:
                drive: {$ref: "#/$defs/machine_settings"}
                coast: {$ref: "#/$defs/machine_settings"}
            synthesis:
              type: object
              description: Sides whose pinion is cut by the machine settings a local synthesis at the mean point finds for this contact (docs/tca.md §9); 'gearpipe settings' prints them.
              additionalProperties: false
              properties:
                drive: {$ref: "#/$defs/contact_design"}
                coast: {$ref: "#/$defs/contact_design"}
      - if: {properties: {type: {enum: [involute, hypoid]}}}
        then:
          required: [pinion_teeth, gear_teeth]
      - if: {properties: {type: {const: hypoid}}}
        then:
          required: [pinion_axis, gear_axis, mean_point]
          properties:
            pinion_axis: {$ref: "#/$defs/axis", description: "pinion axis in the table frame: point [m], direction"}
            gear_axis: {$ref: "#/$defs/axis", description: "gear axis: point [m], direction (their distance is the offset)"}
            mean_point: {type: array, items: {$ref: "#/$defs/number"}, minItems: 3, maxItems: 3,
                         description: "mean point of the flanks [m]; its distances from the axes are the mean radii r_m1, r_m2"}
            pinion_spiral_angle: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 75, description: "β_m1 [deg] (default 50)"}
            drive_pressure_angle: {type: number, minimum: 5, maximum: 45, description: "α_n of the drive flank [deg] (default 20)"}
            coast_pressure_angle: {type: number, minimum: 5, maximum: 45, description: "α_n of the coast flank [deg] (default 20)"}
      - if: {properties: {type: {const: involute}}}
        then:
          required: [normal_module]
          properties:
            normal_module: {type: number, exclusiveMinimum: 0, minimum: 1.0e-4, maximum: 0.1, description: "m_n [m] (0.1 mm to 100 mm)"}
            normal_pressure_angle: {type: number, minimum: 5, maximum: 45, description: "α_n [deg] (default 20)"}
            helix_angle: {type: number, exclusiveMinimum: -60, exclusiveMaximum: 60, description: "β [deg] of the pinion, + right hand; 0 spur (default)"}
            pinion_tip_radius: {type: number, exclusiveMinimum: 0, description: "r_a1 [m] (default standard)"}
            gear_tip_radius: {type: number, exclusiveMinimum: 0, description: "r_a2 [m] (default standard)"}
            centre_distance: {type: number, exclusiveMinimum: 0, description: "operating centre distance a [m] (default: zero backlash)"}
    unevaluatedProperties: false
  blank_design:
    type: object
    description: >
      ISO 23509 data of a spiral bevel or hypoid blank, in millimetres and degrees as the
      standard gives them (docs/tca.md §8): data type I (profile_shift, addendum_factor,
      dedendum_factor, thickness_modification) or type II (mean_addendum_factor, depth_factor,
      clearance_factor, thickness_factor).
    required: [pinion_teeth, gear_teeth, gear_outer_pitch_diameter, face_width, spiral_angle, cutter_radius]
    additionalProperties: false
    properties:
      pinion_teeth: {type: integer, minimum: 1, maximum: 1000, description: "z1 [-]"}
      gear_teeth: {type: integer, minimum: 1, maximum: 1000, description: "z2 [-]"}
      gear_outer_pitch_diameter: {type: number, exclusiveMinimum: 0, description: "d_e2 [mm]"}
      face_width: {type: number, exclusiveMinimum: 0, description: "b2 [mm]"}
      spiral_angle: {type: number, description: "method 0: β_m1 = β_m2; method 1: the desired β_m1 [deg]"}
      cutter_radius: {type: number, exclusiveMinimum: 0, description: "r_c0 [mm]"}
      method: {enum: [0, 1], description: "pitch-cone method: 0 (no offset) or 1 (Gleason's hypoid method) (default 1)"}
      shaft_angle: {type: number, description: "Σ [deg] (default 90)"}
      offset: {type: number, description: "a [mm] (0 for method 0)"}
      drive_pressure_angle: {type: number, description: "α_dD [deg] (default 20)"}
      coast_pressure_angle: {type: number, description: "α_dC [deg] (default 20)"}
      limit_pressure_factor: {type: number, description: "f_αlim [-] (default 1)"}
      profile_shift: {type: number, description: "x_hm1 [-] (type I)"}
      addendum_factor: {type: number, description: "k_hap [-] (type I, default 1)"}
      dedendum_factor: {type: number, description: "k_hfp [-] (type I, default 1.25)"}
      thickness_modification: {type: number, description: "x_smn [-] (type I)"}
      mean_addendum_factor: {type: number, description: "c_ham [-] (type II)"}
      depth_factor: {type: number, description: "k_d [-] (type II)"}
      clearance_factor: {type: number, description: "k_c [-] (type II)"}
      thickness_factor: {type: number, description: "k_t [-] (type II)"}
      gear_addendum_angle: {type: number, description: "θ_a2 [deg] (default 0)"}
      gear_dedendum_angle: {type: number, description: "θ_f2 [deg] (default 0)"}
      backlash_kind: {enum: [outer_normal, outer_transverse, mean_normal, mean_transverse, none], description: "how backlash is given (default none)"}
      backlash: {type: number, minimum: 0, description: "[mm] (default 0)"}
  ease_off:
    type: object
    description: >
      Material taken off the conjugate pinion flank along its normal [m], E = lengthwise ξ² +
      profile η² + bias ξη + pressure η + spiral ξ over ξ = 2ℓ/b (toe −1, heel +1) and η across
      the working depth (bottom −1, top +1), docs/tca.md §9.
    additionalProperties: false
    properties:
      lengthwise: {type: number, description: "lengthwise crowning at the ends of the face [m]"}
      profile: {type: number, description: "profile crowning at the ends of the working depth [m]"}
      bias: {type: number, description: "diagonal relief [m] (positive: toe-top and heel-bottom off)"}
      pressure: {type: number, description: "pressure-angle correction: relief at the top [m]"}
      spiral: {type: number, description: "spiral-angle correction: relief at the heel [m]"}
  contact_design:
    type: object
    description: What the local synthesis makes of one side's contact at the mean point of the pinion flank.
    required: [path_angle, pattern_length, transmission_error]
    additionalProperties: false
    properties:
      path_angle: {type: number, exclusiveMinimum: -90, exclusiveMaximum: 90, description: "direction of the path of contact at the mean point on the pinion's axial section, as the figures draw the flank [deg]: from the toe-to-heel axis towards the top"}
      pattern_length: {type: number, exclusiveMinimum: 0, description: "length of the instantaneous contact pattern along the contact line at the paint thickness [m]"}
      transmission_error: {type: number, exclusiveMinimum: 0, description: "peak-to-peak of the parabolic unloaded transmission error along the line of action at the mean point [m]"}
      paint_thickness: {type: number, exclusiveMinimum: 0, description: "marking compound's thickness [m] (default 6.35e-6)"}
  machine_settings:
    type: object
    description: Cradle-machine settings and blade that cut one side's pinion flank (docs/tca.md §9.2 gives the machine frame).
    required: [radial, cradle_angle, machine_root_angle, blade]
    additionalProperties: false
    properties:
      radial: {type: number, exclusiveMinimum: 0, description: "s_r [m]"}
      cradle_angle: {type: number, description: "q [deg]"}
      machine_root_angle: {type: number, description: "γ_m [deg]"}
      machine_centre_to_back: {type: number, description: "X_D [m], to the pinion's crossing point"}
      sliding_base: {type: number, description: "ΔX_B [m]"}
      blank_offset: {type: number, description: "E_m [m]"}
      ratio_of_roll: {type: number, minimum: 0, description: "R_a = ω_work/ω_cradle [-]"}
      modified_roll_2: {type: number, description: "c2 [1/rad]"}
      modified_roll_3: {type: number, description: "c3 [1/rad²]"}
      tilt: {type: number, minimum: 0, description: "cutter tilt i [deg]"}
      swivel: {type: number, description: "swivel j [deg]"}
      blade:
        type: object
        description: The pinion cutter's blade (side from the flank).
        required: [point_radius, blade_angle]
        additionalProperties: false
        properties:
          point_radius: {type: number, exclusiveMinimum: 0, description: "r_p [m]"}
          blade_angle: {type: number, description: "α [deg]"}
          edge_radius: {type: number, minimum: 0, description: "ρ_f [m]"}
          profile_radius: {type: number, minimum: 0, description: "ρ_w of a curved blade [m] (0: straight)"}
          reference_height: {type: number, minimum: 0, description: "[m] above the tip where a curved blade touches the straight one"}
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
      settle_tol: {$ref: "#/$defs/number"}
      divergence_limit: {$ref: "#/$defs/number"}
      max_growth: {$ref: "#/$defs/number"}
      lyapunov_tol: {$ref: "#/$defs/number"}
      stability: {type: boolean}
      locate_kinks: {type: boolean}
      on_divergence: {enum: [error, mark]}
      max_order: {type: integer, minimum: 1, description: "highest mesh order of the order table (docs/nvh.md); default 6"}
      newton_tol: {$ref: "#/$defs/number"}
      newton_max_iterations: {type: integer}
  continuation:
    type: object
    description: Step control of the continuation (gearpipe.options.ContinuationOptions).
    additionalProperties: false
    properties:
      ds: {$ref: "#/$defs/number"}
      ds_min: {$ref: "#/$defs/number"}
      ds_max: {$ref: "#/$defs/number"}
      max_points: {type: integer}
      tol: {$ref: "#/$defs/number"}
      max_doublings: {type: integer}
      max_turn: {$ref: "#/$defs/number"}
      test_tol: {$ref: "#/$defs/number"}
      max_amplitude: {$ref: "#/$defs/number"}
      newton_max_iterations: {type: integer}
      fd_max_iterations: {type: integer}
      locate_max_iterations: {type: integer}
      switch_max_iterations: {type: integer}

properties:
  baseline:
    $ref: "#/$defs/parameters"
    required: [Tp, xi, eta]
  grid: {$ref: "#/$defs/grid"}
  solver: {$ref: "#/$defs/solver"}
  continuation: {$ref: "#/$defs/continuation"}
  exact:
    type: object
    description: Gear pair and contact-analysis load cases of the exact-model studies.
    additionalProperties: false
    required: [gear_pair]
    properties:
      gear_pair: {$ref: "#/$defs/gear_pair"}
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
      gear_pairs:
        type: object
        description: Gear pairs declared by geometry (gearpipe's own TCA computes their contact tables), by name.
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties: {$ref: "#/$defs/tca_gear_pair"}
      tca_load_cases:
        type: object
        description: >
          Load cases computed by gearpipe's TCA, by name (one namespace with load_cases): the
          workflow writes results/exact/tca/NAME_drive.parquet and NAME_coast.parquet and condenses
          them (the coast flank only with coast: true, the default). Load cases of one gear pair
          at one torque share their tables.
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [gear_pair, pinion_torque]
          properties:
            gear_pair: {type: string, description: "name under exact.gear_pairs"}
            pinion_torque: {type: number, exclusiveMinimum: 0, description: "pinion torque T [N m]"}
            coast:
              type: boolean
              description: >
                true (default): back-side contact on the coast flank's own TCA table (two-flank
                mesh); false: the drive flank's mesh on both sides (symmetric flanks, Eq. 7).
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
