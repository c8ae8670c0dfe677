add_library(tgboa_vision STATIC otsu.cpp components.cpp region_grid.cpp correlator.cpp)
target_link_libraries(tgboa_vision PUBLIC tgboa_core)
