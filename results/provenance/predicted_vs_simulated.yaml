systems: []
amplitudes: [0.1, 0.2, 0.35, 0.5, 0.7, 1.0]
integrator: simulator
random_seed: 0
