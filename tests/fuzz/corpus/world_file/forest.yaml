# A handful of trees (poles) and crates (boxes) across a 60 m flight; the
# straight line hits the pole at 14 m and the crate at 31 m, and there is room
# between them to pass.
name: forest
start: [0, 0, 1.5]
goal: [60, 0, 1.5]
obstacles:
  - pole: {base: [9, 2.5, 0], radius: 0.3, height: 6}
  - pole: {base: [14, 0.1, 0], radius: 0.35, height: 6}
  - pole: {base: [18, -2.8, 0], radius: 0.25, height: 5}
  - box: {center: [24, 2, 1], size: [1.5, 1.5, 2]}
  - pole: {base: [27, -1.5, 0], radius: 0.4, height: 7}
  - box: {center: [31, -0.3, 1.25], size: [1.2, 2.0, 2.5]}
  - pole: {base: [37, 2.2, 0], radius: 0.3, height: 6}
  - pole: {base: [42, -0.6, 0], radius: 0.3, height: 6}
  - box: {center: [47, 1.8, 1.5], size: [2, 1.2, 3]}
  - pole: {base: [52, -2.4, 0], radius: 0.35, height: 6}
