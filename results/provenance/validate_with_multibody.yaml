cassie_systems: [cassie_reduced, cassie_full]
gaits_folder: results/gaits
periods: [1, 3]
swimmer: swimmer_3
eps: [0.1, 0.03, 0.01, 0.003, 0.001]
record: false
random_seed: 0
