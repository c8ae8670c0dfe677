start: [0, 0, 1]
goal: [9, 0, 1]
obstacles:
  - box: {center: [5, 0, 1], size: [1, -2, 1]}
