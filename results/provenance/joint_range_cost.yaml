tables: results
before: studies/data/before_tarsus_range
