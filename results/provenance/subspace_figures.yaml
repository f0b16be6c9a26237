systems: [swimmer_12, cassie_full]
gaits_folder: results/gaits
grid: 25
random_seed: 0
