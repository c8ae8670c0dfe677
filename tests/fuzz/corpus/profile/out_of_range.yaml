pipeline:
  pool_frames: 1
