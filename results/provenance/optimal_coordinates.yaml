systems: [swimmer_3, swimmer_6, swimmer_9, swimmer_12, cassie_reduced, cassie_full]
amplitudes: [0.5, 1.0]
optimal_gaits: results/gaits
figure_systems: [swimmer_12, cassie_full]
random_seed: 0
