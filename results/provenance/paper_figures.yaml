swimmers: [swimmer_3, swimmer_6, swimmer_9, swimmer_12]
cassie: [cassie_reduced, cassie_full]
gaits_folder: results/gaits
grid: 41
random_seed: 0
