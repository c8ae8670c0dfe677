# tgboa_app_lib: everything the CLI does, testable without a process;
# tgboa: the executable (main.cpp only).
# `tgboa analyze`: flags -> report::analyze_images() (src/report).
add_library(tgboa_app_lib STATIC profile.cpp analyze_command.cpp params_command.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_plan tgboa_report tgboa_vision_cv CLI11::CLI11 ${OpenCV_LIBS})
target_include_directories(tgboa_app_lib PUBLIC ${OpenCV_INCLUDE_DIRS} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# `tgboa simulate`: the controller on the quadrotor model (paper 2.4, 3); runs tools/plot_flight.py for --plot.
target_sources(tgboa_app_lib PRIVATE simulate_command.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_flight)
target_compile_definitions(tgboa_app_lib PRIVATE TGBOA_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")

# The real-time pipeline commands (live, replay, send).
target_sources(tgboa_app_lib PRIVATE run_commands.cpp stop_signals.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_pipeline tgboa_ingest tgboa_scene tgboa_sources tgboa_autopilot)
# --view udpout://HOST:PORT on live and replay: the annotated camera to a ground station.
target_link_libraries(tgboa_app_lib PUBLIC tgboa_view)

# `tgboa demo`: closed-loop flight through a simulated world (docs/demo.md; tools/plot_world.py).
target_sources(tgboa_app_lib PRIVATE demo_command.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_demo tgboa_world)
# `tgboa sitl`: the simulated drone as its own process, camera over RTP, MAVLink (docs/sitl.md).
target_sources(tgboa_app_lib PRIVATE sitl_command.cpp)
# `tgboa keygen`: the key files of SRTP and MAVLink signing (docs/security.md).
target_sources(tgboa_app_lib PRIVATE keygen_command.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_sitl)

add_executable(tgboa main.cpp)
target_link_libraries(tgboa PRIVATE tgboa_app_lib)
set_target_properties(tgboa PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Shared by `tgboa simulate --plot` and `tgboa bench`: finds python and runs the scripts in tools/.
target_sources(tgboa_app_lib PRIVATE python_tools.cpp)
# `tgboa bench`: flags -> bench::run_bench() (src/bench; docs/benchmarks.md; tools/plot_bench.py).
target_sources(tgboa_app_lib PRIVATE bench_command.cpp)
target_link_libraries(tgboa_app_lib PUBLIC tgboa_bench)
# Its allocations per frame come from the probe process of src/bench, which
# carries the counting allocator (the tgboa executable must not); building tgboa builds it.
target_compile_definitions(tgboa_app_lib PRIVATE TGBOA_BENCH_ALLOCS_PATH="$<TARGET_FILE:tgboa_bench_allocs>")
add_dependencies(tgboa tgboa_bench_allocs)
