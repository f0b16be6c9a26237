systems: [cassie_reduced, space_snake_20]
gaits_folder: results/gaits
angular_velocities:
- [0.5, 0.0, 0.0]
- [0.0, 0.5, 0.0]
- [0.0, 0.0, 0.5]
- [0.3, -0.4, 0.6]
period: 1.0
free_fall_accuracy: 1.0e-08
error_check_factor: 0.01
random_seed: 0
