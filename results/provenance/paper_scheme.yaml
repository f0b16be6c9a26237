systems: [swimmer_3, swimmer_6, swimmer_9, swimmer_12, cassie_reduced, cassie_full]
gaits_folder: results/gaits
max_iterations: 0
progress_every: 10.0
random_seed: 0
