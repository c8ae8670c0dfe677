# The natural profile: the demo's (pipelines/demo.yaml) with a vision stage
# for scenes that look like the world: sky above the horizon, textured ground
# below it, obstacles darker or brighter than either; and, when there is no
# daylight sky over a darker ground, for the flat scenes of the demo's camera,
# noisy and low in contrast as well. `tgboa demo --config
# pipelines/natural.yaml` flies it through natural scenes; the vision section
# is whole, so `tgboa analyze --config pipelines/natural.yaml` on still
# frames (read on top of the paper's profile) decides as the flights do.
# Why each one, and what it buys: docs/robustness.md.

vision:
  prefilter: box3            # a 3x3 mean before every threshold: pixel noise / 3
  min_contrast_levels: 40    # a frame (band) without contrast has no objects; filtered noise is far below 40
  sky_min_contrast_levels: 50  # a sky's gradient and clouds are not: the sky band keeps the demo's 50
  uniform_object_level: 128
  safety_margin_px: 16       # as the demo: the vehicle's 0.25 m clear of edges
  horizon: level             # sky and ground split apart at the level camera's horizon (the row cy) ...
  sky_contrast_levels: 30    # split only under a daylight sky: its median 30 above the ground's ...
  sky_contrast_frames: 90    # ... averaged over about a second of frames (otherwise one image, bright objects)
  sky_bright_share: 0.15     # ... or its brightest 15% 30 above the ground's brightest 5%: near obstacles hide the median
  sky_polarity: dark         # against the sky, obstacles are the darker class
  ground_polarity: minority  # on the ground: darker or brighter than it
  ground_threshold: row_median  # each ground row against its own median: the ground changes with distance
  row_median_k: 2.0
  row_median_floor_levels: 20
  min_object_area_px: 64     # specks of texture or noise are not obstacles (the margin would grow them)
  horizon_continuation_levels: 10  # an obstacle at the horizon continues into the other band while within 10 levels of itself
  horizon_continuation_min_width_px: 16  # ... when at least 16 px wide there (slivers at the frame's edges are not)

render:
  style: natural
