add_library(tgboa_plan STATIC trajectory_planner.cpp trajectory.cpp equations.cpp selector.cpp frame_analyzer.cpp)
target_link_libraries(tgboa_plan PUBLIC tgboa_vision Eigen3::Eigen)
