systems: [space_snake_20, cassie_full]
goals: 20
distance_range: [0.5, 1.5]
random_seed: 0
drag_ratio_error: 0.2
mass_error: 0.1
results_folder: results
rotation_range: [0.3, 1.0]
torque_noise: 0.05
tumbling_system: cassie_full
tumbling_goal: [0.39, 1.47, 0.45]
tumbling_angular_velocity: [0.05, 0.2, 0.05]
tumbling_time: 10.0
tumbling_seed: 1
