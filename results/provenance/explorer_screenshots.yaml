systems: [swimmer_12, cassie_full]
gaits_folder: results/gaits
width: 1760
height: 1000
play_seconds: 1.3
random_seed: 0
