system: cassie_full
gait: results/gaits/cassie_full_executable.json
period: 1.0
periods: [1]
record: false
