system: kinematic_snake_3
rolling_resistances: [0.0, 0.001, 0.003, 0.01, 0.03, 0.05]
results_folder: results
