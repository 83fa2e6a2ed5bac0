# A small configuration for the tests (tests/test_workflow.py) and `snakemake --lint`: two
# harmonic studies on a five-point grid (one with continuation) and one steady-state detail.
# Run it from the repository's root:  snakemake --directory .test --cores 2
# (results go to .test/results/).

baseline:                       # the baseline of config/config.yaml
  Tp: 2.0
  xi: 0.03
  eta: 0.75
  ea_1: 0.5
  phie_1: 1.5707963267948966
  ka_1: 0.05
  phik_1: -2.5132741228718345
  lpa_1: 0.01
  phip_1: 0.0
  lga_1: 0.01
  phig_1: 0.0

grid: {start: 0.9, stop: 1.1, step: 0.05}

solver: {steps_per_period: 64, transient_periods: 40, record_periods: 16, max_period: 8}

studies:
  mean_load:
    title: Mean load
    continuation: true
    vary:
      Tp: [0.2, 2.0]
  mesh_damping:
    vary:
      Tp: [0.2]
      xi: [0.03, 0.12]

details:
  light:
    study: mean_load
    case: {Tp: 0.2}
    direction: up
    omega: [0.95, 1.0]
