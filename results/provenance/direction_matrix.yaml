systems: [swimmer_3, inertial_swimmer_3, kinematic_snake_3, diff_drive_3wheel, cassie_reduced,
  kinematic_snake_5, swimmer_5, swimmer_6, swimmer_9, cassie_full, swimmer_12, space_snake_20]
seeds: [default, reference]
time_limit: 180.0
kill_after: 60.0
workers: 2
random_seed: 0
