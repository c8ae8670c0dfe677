# `tgboa sitl` (docs/sitl.md). The simulated autopilot itself (MAVLink in and
# out, the controller on the model) has no threads, sockets or GStreamer, so
# its unit tests build without them.
add_library(tgboa_sitl_autopilot STATIC autopilot.cpp autopilot_params.cpp)
target_link_libraries(tgboa_sitl_autopilot PUBLIC tgboa_mavlink tgboa_flight tgboa_core tgboa_options)
