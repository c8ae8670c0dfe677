# `tgboa sitl` (docs/sitl.md). The simulated autopilot itself (MAVLink in and
# out, the controller on the model) has no threads, sockets or GStreamer, so
# its unit tests build without them.
add_library(tgboa_sitl_autopilot STATIC autopilot.cpp autopilot_params.cpp)
target_link_libraries(tgboa_sitl_autopilot PUBLIC tgboa_mavlink tgboa_flight tgboa_core tgboa_options)
# The process around it: the physics, MAVLink receive and camera threads, the
# flight's referee and the summary (sitl.json, the text `tgboa sitl` prints).
add_library(tgboa_sitl STATIC sitl_runner.cpp)
target_link_libraries(tgboa_sitl PUBLIC tgboa_sitl_autopilot tgboa_mavlink_link tgboa_demo tgboa_world tgboa_ingest
                      nlohmann_json::nlohmann_json fmt::fmt)
# `tgboa demo --transport mavlink`: the SITL and the live pipeline with its
# MAVLink vehicle, one world, over loopback RTP and MAVLink.
target_sources(tgboa_sitl PRIVATE mavlink_flight.cpp)
target_link_libraries(tgboa_sitl PUBLIC tgboa_autopilot)
