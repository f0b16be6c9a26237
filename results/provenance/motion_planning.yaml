systems: [swimmer_3, swimmer_6]
goals: 20
distance_range: [0.5, 1.5]
random_seed: 0
drag_ratio_error: 0.2
mass_error: 0.1
results_folder: results
