# The bench module: the harness of `tgboa bench` (tgboa_bench), the counting
# allocator (tgboa_alloc_counter) and the allocation probe (tgboa_bench_allocs).
add_library(tgboa_bench STATIC stock_chain.cpp stock_path.cpp recording.cpp pipeline_frame.cpp pipeline_runs.cpp
                               udp_port.cpp alloc_probe.cpp control_step.cpp path_report.cpp bench_run.cpp
                               mavlink_responder.cpp)
target_link_libraries(tgboa_bench PUBLIC tgboa_autopilot tgboa_sources tgboa_pipeline tgboa_ingest tgboa_scene tgboa_flight tgboa_plan
                                         tgboa_vision_cv nlohmann_json::nlohmann_json fmt::fmt ${OpenCV_LIBS})
target_include_directories(tgboa_bench PUBLIC ${OpenCV_INCLUDE_DIRS})

# Replaces the global operator new/delete with counting versions: link it
# only into the probe below and into test and benchmark binaries, never into
# tgboa or a library.
add_library(tgboa_alloc_counter STATIC alloc_counter.cpp)
target_link_libraries(tgboa_alloc_counter PUBLIC tgboa_options)

# `tgboa bench` runs this for its allocations per frame (TGBOA_BENCH_ALLOCS_PATH
# in src/app); it needs the run profile, hence tgboa_app_lib.
add_executable(tgboa_bench_allocs alloc_probe_main.cpp)
target_link_libraries(tgboa_bench_allocs PRIVATE tgboa_bench tgboa_alloc_counter tgboa_app_lib)
set_target_properties(tgboa_bench_allocs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
