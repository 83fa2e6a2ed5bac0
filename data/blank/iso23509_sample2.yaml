# ISO 23509:2016 Annex F, sample 2: a hypoid pair 13/42 with a = 15 mm, method 1 (Gleason),
# face milling, its tooth depths as data type II. `gearpipe blank data/blank/iso23509_sample2.yaml`
# prints its blank (docs/tca.md §8); tests/test_tca_blank.py checks it against the values the
# standard prints.
method: 1
shaft_angle: 90.0
offset: 15.0                      # a [mm]
pinion_teeth: 13
gear_teeth: 42
gear_outer_pitch_diameter: 170.0  # d_e2 [mm]
face_width: 30.0                  # b2 [mm]
spiral_angle: 50.0                # desired pinion mean spiral angle [deg]
cutter_radius: 63.5               # r_c0 [mm]
drive_pressure_angle: 20.0
coast_pressure_angle: 20.0
limit_pressure_factor: 1.0
mean_addendum_factor: 0.35        # c_ham
depth_factor: 2.0                 # k_d
clearance_factor: 0.125           # k_c
thickness_factor: 0.1             # k_t
backlash_kind: outer_transverse
backlash: 0.2                     # [mm]
gear_addendum_angle: 1.0          # θ_a2 [deg]
gear_dedendum_angle: 4.0          # θ_f2 [deg]
