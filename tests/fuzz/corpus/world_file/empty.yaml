# Nothing to avoid: the baseline flight, 30 m straight ahead.
name: empty
start: [0, 0, 1.5]
goal: [30, 0, 1.5]
obstacles: []
