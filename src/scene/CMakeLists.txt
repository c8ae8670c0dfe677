add_library(tgboa_scene STATIC obstacle_scene.cpp)
target_link_libraries(tgboa_scene PUBLIC tgboa_options ${OpenCV_LIBS})
target_include_directories(tgboa_scene PUBLIC ${OpenCV_INCLUDE_DIRS})
