add_library(tgboa_vision STATIC otsu.cpp components.cpp region_grid.cpp correlator.cpp)
target_link_libraries(tgboa_vision PUBLIC tgboa_core)
# GCC's -O2 uses the "very cheap" vectoriser cost model, which leaves the
# per-pixel threshold loop scalar (it needs an epilogue); the dynamic model
# vectorises it (BM_Otsu in bench/vision_bench.cpp shows the difference).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(tgboa_vision PRIVATE -fvect-cost-model=dynamic)
endif()

# The one OpenCV-aware piece of vision: tgboa/vision/gray_view_of.hpp, a
# core::GrayView over a cv::Mat. Header only, so tgboa_vision stays OpenCV-free.
add_library(tgboa_vision_cv INTERFACE)
target_link_libraries(tgboa_vision_cv INTERFACE tgboa_core ${OpenCV_LIBS})
target_include_directories(tgboa_vision_cv INTERFACE ${OpenCV_INCLUDE_DIRS})
