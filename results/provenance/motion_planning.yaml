systems: [swimmer_12, swimmer_6, swimmer_3]
goals: 20
distance_range: [0.5, 1.5]
random_seed: 0
drag_ratio_error: 0.2
mass_error: 0.1
rolling_resistance: 0.0
results_folder: results
rotation_range: [0.3, 1.0]
torque_noise: 0.05
tumbling_system: ''
tumbling_goal: [0.39, 1.47, 0.45]
tumbling_angular_velocity: [0.05, 0.2, 0.05]
tumbling_time: 10.0
tumbling_seed: 1
backend: processes
workers: 2
scheduler: ''
