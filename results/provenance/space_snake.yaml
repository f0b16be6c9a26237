system: space_snake_20
order: 2
options:
  solver: snopt
  max_iterations: 300
  objective: exact
  coordinates_update: hybrid
  trust_region: 0.0
  live_iterations: 60
  fixed_rounds: 3
  rounds: 6
  round_tolerance: 0.001
  tolerance: 1.0e-05
  line_samples: 24
  cone_phases: 48
  cone_radial: 6
  limit_samples: 128
  zero_other_directions: true
  other_directions_band: 0.01
  band_tolerance: 0.02
  estimate_tolerance: 0.05
  time_limit: 0.0
  progress_every: 2.0
periods: [1, 3]
record: false
random_seed: 0
