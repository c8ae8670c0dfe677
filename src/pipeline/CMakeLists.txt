add_library(tgboa_pipeline STATIC pipeline.cpp simulated_vehicle.cpp realtime.cpp telemetry_writer.cpp control_loop.cpp replan_policy.cpp
                                  goal_planner.cpp memory_source.cpp run_summary.cpp)
target_link_libraries(tgboa_pipeline PUBLIC tgboa_flight tgboa_plan ${OpenCV_LIBS})
target_include_directories(tgboa_pipeline PUBLIC ${OpenCV_INCLUDE_DIRS})
