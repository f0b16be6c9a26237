families: ['swimmer_3:x', 'swimmer_3:theta', 'swimmer_6:x']
gaits: results/gaits
time_limit: 300.0
