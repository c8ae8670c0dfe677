# The simulated world a camera sees (tgboa demo's closed loop): obstacles, world files, the
# seeded generator and the renderer. Plain code, no threads or I/O beyond
# reading a world file.
add_library(tgboa_world STATIC obstacle.cpp world.cpp world_file.cpp world_generator.cpp world_camera.cpp)
target_link_libraries(tgboa_world PUBLIC tgboa_core tgboa_plan tgboa_options Eigen3::Eigen ${OpenCV_LIBS})
target_include_directories(tgboa_world PUBLIC ${OpenCV_INCLUDE_DIRS})
