system: cassie_full
gait: results/gaits/cassie_full_executable.json
period: 1.0
periods: [1]
time_steps: [0.0005, 0.00025, 0.000125]
record: false
