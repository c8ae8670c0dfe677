vision:
  polarity: dark
  min_object_area_px: 50
plan:
  distance_m: 5
