# The vehicle port over MAVLink (tgboa live --mavlink): the link's threads,
# plans turned into setpoints, the camera's blocked directions as
# OBSTACLE_DISTANCE. Frame conversions are header-only (frames.hpp).
add_library(tgboa_autopilot STATIC mavlink_vehicle.cpp plan_follower.cpp obstacle_cells.cpp)
target_link_libraries(tgboa_autopilot PUBLIC tgboa_pipeline tgboa_mavlink_link fmt::fmt)
