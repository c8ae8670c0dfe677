# Highway (libhwy-dev) for the per-pixel kernels of simd_rows.cpp: one copy
# per SIMD target (SSE4/AVX2/AVX-512 on x86, NEON/SVE on Arm, and a scalar
# fallback) chosen at run time for the CPU.
find_package(hwy REQUIRED)

add_library(tgboa_vision STATIC otsu.cpp horizon_continuation.cpp components.cpp region_grid.cpp correlator.cpp prefilter.cpp simd_rows.cpp)
target_link_libraries(tgboa_vision PUBLIC tgboa_core PRIVATE hwy::hwy)
# foreach_target.h re-includes simd_rows.cpp by name (HWY_TARGET_INCLUDE).
target_include_directories(tgboa_vision PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The same re-inclusion defines each kernel once per target: it must stay its own translation unit in a
# unity build (CMAKE_UNITY_BUILD, the sanitizer presets).
set_source_files_properties(simd_rows.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# The one OpenCV-aware piece of vision: tgboa/vision/gray_view_of.hpp, a
# core::GrayView over a cv::Mat. Header only, so tgboa_vision stays OpenCV-free.
add_library(tgboa_vision_cv INTERFACE)
target_link_libraries(tgboa_vision_cv INTERFACE tgboa_core ${OpenCV_LIBS})
target_include_directories(tgboa_vision_cv INTERFACE ${OpenCV_INCLUDE_DIRS})
