# tgboa run profile reproducing the paper (and equal to the built-in default;
# tests/app/profile_test.cpp checks that). Every key, its range and unit are in
# docs/configuration.md (`tgboa params --markdown`).

camera:
  fx_px: 1000.0        # with fy below and d = 10 m, reproduces Tables 3-5
  fy_px: 979.59
  cx_px: auto          # image centre, W/2
  cy_px: auto          # image centre, H/2

vision:
  polarity: bright     # objects are white in the Otsu binary image (section 2.2)
  min_object_area_px: 0
  safety_margin_px: 0
  grid_rows: 4         # 4 x 4 cells: R1 (central 2 x 2) + R2..R13
  grid_cols: 4
  overlap_tolerance_px: 0   # free iff A = 0 (eq. 1)

plan:
  distance_m: 10.0     # x_k of Tables 3-5
  goal_direction: [1.0, 0.0, 0.0]   # straight ahead, body FLU
  clearance_weight_rad: 0.05
  hysteresis_rad: 0.05
  waypoint_count: 5    # section 3.1: five points ...
  hold_s: 5.0          # ... each held 5 s, 25 s in all
