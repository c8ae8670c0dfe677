add_library(tgboa_plan STATIC trajectory_planner.cpp trajectory.cpp equations.cpp selector.cpp frame_analyzer.cpp)
target_link_libraries(tgboa_plan PUBLIC tgboa_vision Eigen3::Eigen)
# References for the controller (paper 3.1), flown by the control thread.
target_sources(tgboa_plan PRIVATE reference_segment.cpp reference_queue.cpp)
target_link_libraries(tgboa_plan PUBLIC tgboa_control)
