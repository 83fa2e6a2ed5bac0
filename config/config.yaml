# gearpipe default studies: the six harmonic studies of Wang, Lim & Li (2007), MODEL.md §3.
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

details:
  light_load_time_histories:     # the Tp~ = 0.2 time histories, increasing sweep
    study: mean_load
    case: {Tp: 0.2}
    direction: up
    omega: [0.55, 0.625, 0.7, 0.775, 0.85]
