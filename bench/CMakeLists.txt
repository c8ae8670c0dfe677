# Google Benchmark binaries; each checks its own output (SkipWithError) and
# reports heap allocations per iteration through tgboa_alloc_counter
# (src/bench, shared with the zero-allocation tests).

add_executable(vision_bench vision_bench.cpp)
# The stock chain it times beside ours is tgboa_bench's (the one `tgboa bench` runs).
# BM_ChainNatural reads pipelines/natural.yaml (tgboa_app_lib) and renders natural frames (tgboa_world).
target_link_libraries(vision_bench PRIVATE tgboa_plan tgboa_bench tgboa_test_support tgboa_alloc_counter
                      tgboa_app_lib tgboa_world benchmark::benchmark ${OpenCV_LIBS})
target_compile_definitions(vision_bench PRIVATE TGBOA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench PRIVATE tgboa_plan tgboa_control tgboa_dynamics tgboa_alloc_counter benchmark::benchmark)

# One hop of core::SpscRing between two threads (ping-pong), as the pipeline's stages use it.
add_executable(ring_bench ring_bench.cpp)
target_link_libraries(ring_bench PRIVATE tgboa_core tgboa_alloc_counter benchmark::benchmark)

# MAVLink 2 signing: one SET_POSITION_TARGET_LOCAL_NED encoded and parsed, unsigned vs signed and verified.
add_executable(signing_bench signing_bench.cpp)
target_link_libraries(signing_bench PRIVATE tgboa_mavlink tgboa_alloc_counter benchmark::benchmark)

# Blocked-region recall and precision of a profile's vision on still natural frames (docs/robustness.md),
# and its chain's median time and allocations per frame. A quality measure; no Google Benchmark.
add_executable(natural_stills natural_stills.cpp)
target_link_libraries(natural_stills PRIVATE tgboa_app_lib tgboa_world tgboa_alloc_counter ${OpenCV_LIBS})
