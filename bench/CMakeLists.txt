# Google Benchmark binaries; each checks its own output (SkipWithError) and
# reports heap allocations per iteration through alloc_counter.
add_library(tgboa_alloc_counter STATIC alloc_counter.cpp)
target_link_libraries(tgboa_alloc_counter PUBLIC tgboa_options)
target_include_directories(tgboa_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE tgboa_plan tgboa_test_support tgboa_alloc_counter benchmark::benchmark ${OpenCV_LIBS})
