camera:
 ? cx_px: au
