cassie_systems: [cassie_reduced, cassie_full]
gaits_folder: results/gaits
periods: [1]
swimmer: swimmer_3
eps: [0.1]
free_fall_accuracy: 1.0e-08
drag_accuracy: 1.0e-09
error_check_factor: 0.1
record: true
random_seed: 0
