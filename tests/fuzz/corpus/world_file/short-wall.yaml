name: short-wall
start: [0, 0, 1.5]
goal: [16, 0, 1.5]
obstacles:
  - box: {center: [9, 0, 1.5], size: [0.4, 5, 3]}
