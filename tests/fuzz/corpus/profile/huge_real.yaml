camera:
  cx_px: auto
  fx_px: 1e400
