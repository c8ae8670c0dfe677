# The natural profile: the demo's (pipelines/demo.yaml) with a vision stage
# for scenes that look like the world: sky above the horizon, textured ground
# below it, obstacles darker or brighter than either. `tgboa demo --config
# pipelines/natural.yaml` flies it through natural scenes; the vision section
# is whole, so `tgboa analyze --config pipelines/natural.yaml` on still
# frames (read on top of the paper's profile) decides as the flights do.
# Why each one, and what it buys: docs/robustness.md.

vision:
  min_contrast_levels: 50    # as the demo: a band without contrast has no objects
  uniform_object_level: 128
  safety_margin_px: 16       # as the demo: the vehicle's 0.25 m clear of edges
  horizon: level             # sky and ground split apart at the level camera's horizon (the row cy) ...
  sky_contrast_levels: 0     # always split (30: only with a daylight sky above a darker ground; docs/robustness.md)
  sky_polarity: dark         # against the sky, obstacles are the darker class
  ground_polarity: minority  # on the ground: darker or brighter than it
  ground_threshold: row_median  # each ground row against its own median: the ground changes with distance
  row_median_k: 2.0
  row_median_floor_levels: 20
  min_object_area_px: 64     # specks of texture or noise are not obstacles (the margin would grow them)

render:
  style: natural
