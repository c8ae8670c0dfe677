# The changes the natural profile makes to the demo's (pipelines/demo.yaml,
# itself on top of the paper's) for scenes that look like the world: sky
# above the horizon, textured ground below it, obstacles darker or brighter
# than either. `tgboa demo --config pipelines/natural.yaml` flies it; the
# world camera draws natural scenes with it. Why each one: docs/robustness.md.

vision:
  horizon: level             # sky and ground split apart at the level camera's horizon (the row cy)
  sky_polarity: dark         # against the sky, obstacles are the darker class
  ground_polarity: minority  # on the ground: darker or brighter than it
  ground_threshold: row_median  # each ground row against its own median: the ground changes with distance
  row_median_k: 2.0
  row_median_floor_levels: 20
  min_object_area_px: 64     # specks of texture or noise are not obstacles (the margin would grow them)

render:
  style: natural
