# gearpipe default studies: the six harmonic studies of Wang, Lim & Li (2007), docs/model.md §6,
# a drive/coast flank study (docs/model.md §4a) and the exact-model studies.
# Checked against gearpipe/schemas/config.schema.yaml; an unknown key is an error.
# The README ("Configuration") documents every key.

# Case parameters of the baseline; every study varies some of them.
baseline:
  Tp: 2.0                       # mean pinion load Tp~
  xi: 0.03                      # mesh damping parameter ξ
  eta: 0.75                     # system parameter η
  ea_1: 0.5                     # kinematic TE, harmonic 1: amplitude (units of b)
  phie_1: 1.5707963267948966    #   and phase π/2 [rad]
  ka_1: 0.05                    # mesh stiffness, harmonic 1
  phik_1: -2.5132741228718345   #   phase −4π/5 [rad]
  lpa_1: 0.01                   # pinion rotation radius, harmonic 1
  phip_1: 0.0
  lga_1: 0.01                   # gear rotation radius, harmonic 1
  phig_1: 0.0

# Frequency grid ω~ = ω/ωn, both ends included.
grid: {start: 0.25, stop: 2.5, step: 0.0125}

# Fixed-step RK4 integrator and steady-state classification.
solver:
  steps_per_period: 256
  transient_periods: 200
  record_periods: 64
  max_period: 32
  period_tol: 1.0e-5

studies:
  mean_load:
    title: Mean load
    continuation: true            # periodic branches, stability and bifurcations of every case
    vary:
      Tp: [0.1, 0.2, 0.4, 1.0, 2.0, 5.0]
  mesh_damping:
    title: Mesh damping
    vary:
      Tp: [0.2, 2.0]
      xi: [0.01, 0.03, 0.06, 0.12, 0.24]
  stiffness_variation:
    title: Mesh stiffness variation
    vary:
      Tp: [0.2, 2.0]
      ka_1: [0.0, 0.1, 0.2, 0.3]
    # ka_1 = 0.3 makes the linear part parametrically unstable near ω~ = 2 (see below).
    solver: {on_divergence: mark}
  rotation_radius_variation:
    title: Rotation radius variation
    vary:
      Tp: [0.2, 2.0]
      lpa_1: [0.0, 0.1, 0.15, 0.18]
    tie: {lga_1: lpa_1}          # λga_1 = λpa_1 in every case
    # With λpa_1 = λga_1 ≥ 0.15 the stiffness term of Eq. (6a) varies by ±30 % and more: the
    # model is parametrically unstable near ω~ = 2 (Floquet multiplier > 1, and f(p~) is linear
    # at large |p~|), so such frequencies are recorded as unbounded instead of stopping the job.
    solver: {on_divergence: mark}
  kinematic_te_variation:
    title: Kinematic transmission error variation
    vary:
      Tp: [0.2, 2.0]
      ea_1: [0.01, 0.1, 0.5, 0.8]
  system_parameter:
    title: System parameter
    vary:
      Tp: [0.2, 2.0]
      eta: [0.1, 0.75, 1.5, 3.0, 6.0]

  flank_asymmetry:
    title: Drive and coast flanks at light load
    # Back-side contact on a coast flank of its own (docs/model.md §4a): its mean stiffness km
    # (over the drive flank's) and its kinematic TE amplitude ea_1. km = 1, ea_1 = 0.5 is the
    # symmetric pair of the other studies.
    vary:
      Tp: [0.2]
      coast.km: [1.0, 1.5]
      coast.ea_1: [0.5, 0.25]

  # ---- exact mesh model from contact analysis (docs/model.md §4) -------------------------
  exact_mesh_vs_harmonic:
    title: Exact vs fundamental-harmonic mesh model
    model: exact
    vary:
      load_case: [T125, T500]
      mesh: [exact, harmonic_1]     # harmonic_1: first Fourier harmonic of the same data
    solver: {on_divergence: mark}   # k~ varies strongly in the sample data (see exact_mesh_damping)
  exact_mean_load:
    title: Mean load, exact mesh model
    model: exact
    continuation: true
    vary:
      load_case: [T125, T200, T500, T1000]
    solver: {on_divergence: mark}   # parametric instability near ω~ = 1 and 2 (see exact_mesh_damping)
  exact_mesh_damping:
    title: Mesh damping ratio, exact mesh model at 125 N m
    model: exact
    vary:
      load_case: [T125]
      # Mesh damping ratio ζ, as exact.gear_pair.damping_ratio (so ζ = 0.03 is the T125 case of
      # exact_mean_load); the tables show both ζ and ξ = ζ/(1+η) of Eq. (6a).
      damping_ratio: [0.01, 0.03, 0.06, 0.12]
    # The sample data's k~ varies by ±37 % at 125 N m (±29 % at 1000 N m), more than in the
    # source's TCA data: the model is then parametrically unstable near ω~ = 2 and, at low
    # damping, ω~ = 1, so such frequencies are recorded as unbounded.
    solver: {on_divergence: mark}

details:
  light_load_time_histories:     # the Tp~ = 0.2 time histories, increasing sweep
    study: mean_load
    case: {Tp: 0.2}
    direction: up
    omega: [0.55, 0.625, 0.7, 0.775, 0.85]
  exact_loads:                   # each load case at ω~ = 1.975 (no case: one detail per case)
    study: exact_mean_load
    omega: [1.975]
  exact_damping:                 # each damping ratio at ω~ = 1.8625
    study: exact_mesh_damping
    omega: [1.8625]

# Gear pair and load cases of the exact-model studies. The shipped tables come from gearpipe's
# own simplified contact model of the baseline hypoid pair (gearpipe sample-data), not from
# a TCA program; replace them with your TCA output.
exact:
  gear_pair:
    pinion_teeth: 10
    gear_teeth: 43
    pinion_inertia: 0.002          # kg m²
    gear_inertia: 0.05             # kg m²
    backlash: 2.0e-5               # total backlash 2b [m]
    damping_ratio: 0.03            # mesh damping ratio ζ (exact-model studies run at ξ = ζ/(1+η))
    pinion_axis: {point: [0.0, 0.0, 0.0], direction: [0.0, 0.0, 1.0]}
    gear_axis: {point: [0.0318, 0.0, 0.16798635534354062], direction: [0.0, 1.0, 0.0]}
  load_cases:
    T125: data/hypoid/T125.csv
    T200: data/hypoid/T200.csv
    T500: data/hypoid/T500.csv
    T1000: data/hypoid/T1000.csv
