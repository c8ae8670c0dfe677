# One wall across the straight path, 20 m ahead: 0.4 m thick, 6 m wide, 3 m
# tall, so the drone (at 1.5 m) must go round either end or over the top.
name: wall
start: [0, 0, 1.5]
goal: [40, 0, 1.5]
obstacles:
  - box: {center: [20, 0, 1.5], size: [0.4, 6, 3]}
