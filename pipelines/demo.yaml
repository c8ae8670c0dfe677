# The changes `tgboa demo` makes to the paper's profile (pipelines/paper.yaml)
# for a closed-loop flight to a goal; its built-in profile is exactly this
# file applied to the paper's (a test checks it). `tgboa demo --config F`
# reads F on top of these. Why each one: docs/demo.md.

reference:
  mode: cruise               # constant 2 m/s along each vector, blended from the current velocity

vision:
  min_contrast_levels: 50    # an empty view is not half obstacles
  uniform_object_level: 128  # ... but a view filled by one obstacle is all blocked
  safety_margin_px: 16       # obstacles dilated: keep the vehicle's 0.25 m clear of edges

plan:
  clearance_weight_rad: 0.4  # prefer regions whose neighbours are free: the body is wider than a ray

pipeline:
  replan: better             # follow the selector back towards the goal once past an obstacle
  escape_after_s: 2.0        # nothing free for 2 s: climb 1.5 m and look again
  progress_period_s: 1.0
