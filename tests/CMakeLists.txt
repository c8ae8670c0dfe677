# tgboa_add_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
# One GoogleTest binary per module; tests are discovered into CTest.
function(tgboa_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  # tsan_options.cpp: suppressions and GLib set-up under TSan, empty otherwise.
  add_executable(${name} ${T_SOURCES} ${PROJECT_SOURCE_DIR}/tests/support/tsan_options.cpp)
  target_link_libraries(${name} PRIVATE ${T_LIBS} tgboa_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TGBOA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The pure-only build (TGBOA_PURE_ONLY) has no CLI, and none of its tests starts one.
  if(TARGET tgboa)
    target_compile_definitions(${name} PRIVATE TGBOA_CLI_PATH="$<TARGET_FILE:tgboa>")
  endif()
  # Tests that stream at 90 fps in real time run alone: a parallel test
  # starving the receiver for 20 ms would drop frames and fail them.
  set(serial FALSE)
  if("integration" IN_LIST T_LABELS OR "pipeline" IN_LIST T_LABELS OR "bench" IN_LIST T_LABELS OR
     "interop" IN_LIST T_LABELS)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial})
  # The TSan pass runs the threaded tests only (tools/test: -L 'pipeline|integration'), so it builds only
  # these binaries (target threaded_tests), not the whole tree.
  if("integration" IN_LIST T_LABELS OR "pipeline" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY TGBOA_THREADED_TESTS ${name})
  endif()
endfunction()

add_library(tgboa_test_support STATIC support/synthetic_frames.cpp support/run_process.cpp)
# The loopback helpers, for the live tests only (not in the pure-only build).
if(NOT TGBOA_PURE_ONLY)
  target_sources(tgboa_test_support PRIVATE support/udp_fault_relay.cpp support/rtp_garbage.cpp)
  # free_udp_port() of the loopback tests is bench::free_udp_port.
  target_link_libraries(tgboa_test_support PUBLIC tgboa_bench)
endif()
target_link_libraries(tgboa_test_support PUBLIC tgboa_vision tgboa_vision_cv tgboa_options ${OpenCV_LIBS})
target_include_directories(tgboa_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests ${OpenCV_INCLUDE_DIRS})

# tgboa_alloc_counter (src/bench): the counting global operator new, linked
# only into binaries that measure allocations.

tgboa_add_test(core_test SOURCES core/params_test.cpp core/latency_histogram_test.cpp core/spsc_ring_test.cpp
               core/pacer_test.cpp core/printable_test.cpp core/key_file_test.cpp LIBS tgboa_core LABELS unit)
tgboa_add_test(vision_test SOURCES vision/otsu_test.cpp vision/components_test.cpp vision/region_grid_test.cpp
               vision/correlator_test.cpp vision/gray_view_of_test.cpp vision/fused_label_test.cpp
               vision/horizon_test.cpp vision/prefilter_test.cpp
               LIBS tgboa_vision tgboa_vision_cv tgboa_plan ${OpenCV_LIBS} tgboa_bench tgboa_alloc_counter LABELS unit)
tgboa_add_test(plan_test SOURCES plan/trajectory_test.cpp plan/selector_test.cpp plan/paper_experiments_test.cpp
               LIBS tgboa_plan LABELS unit)
# The pure-only build (TGBOA_PURE_ONLY) has the unit tests of the pure libraries alone: the
# blocks between if(NOT TGBOA_PURE_ONLY) and endif() are left out of it.
if(NOT TGBOA_PURE_ONLY)
# The report module (src/report): analyze's text, JSON and overlay, image loading, the plan-file reader.
tgboa_add_test(report_test SOURCES report/analysis_report_test.cpp report/plan_file_test.cpp report/overlay_test.cpp
               LIBS tgboa_report LABELS unit)
tgboa_add_test(app_test SOURCES app/analyze_cli_test.cpp app/profile_test.cpp LIBS tgboa_app_lib LABELS cli)
add_dependencies(app_test tgboa)

add_executable(tgboa_make_samples support/make_samples.cpp)
target_link_libraries(tgboa_make_samples PRIVATE tgboa_test_support)
endif()  # NOT TGBOA_PURE_ONLY
tgboa_add_test(dynamics_test SOURCES dynamics/quadrotor_model_test.cpp LIBS tgboa_dynamics LABELS unit)
tgboa_add_test(control_test SOURCES control/gains_test.cpp control/tracking_metrics_test.cpp control/closed_loop_test.cpp
               LIBS tgboa_control tgboa_plan tgboa_flight tgboa_alloc_counter LABELS unit)
# The off-line flight loop, `tgboa simulate` as a call, the controller CSV schema.
tgboa_add_test(flight_test SOURCES flight/fly_test.cpp flight/simulation_test.cpp flight/control_csv_test.cpp
               LIBS tgboa_flight LABELS unit)
tgboa_add_test(reference_test SOURCES plan/reference_test.cpp LIBS tgboa_plan tgboa_alloc_counter LABELS unit)
if(NOT TGBOA_PURE_ONLY)
tgboa_add_test(pipeline_test SOURCES pipeline/replan_policy_test.cpp pipeline/control_loop_test.cpp
               pipeline/pipeline_test.cpp LIBS tgboa_pipeline LABELS pipeline)
tgboa_add_test(stream_loss_test SOURCES pipeline/stream_loss_test.cpp LIBS tgboa_pipeline nlohmann_json::nlohmann_json
               LABELS pipeline)
tgboa_add_test(failure_test SOURCES pipeline/failure_test.cpp LIBS tgboa_pipeline nlohmann_json::nlohmann_json
               LABELS pipeline)
tgboa_add_test(pipeline_alloc_test SOURCES pipeline/allocation_test.cpp LIBS tgboa_pipeline tgboa_alloc_counter
               LABELS pipeline)
tgboa_add_test(goal_planner_test SOURCES pipeline/goal_planner_test.cpp LIBS tgboa_pipeline LABELS unit)
tgboa_add_test(simulate_cli_test SOURCES app/simulate_cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(simulate_cli_test tgboa)
# `tgboa params --config` on the profile corpus: accepted, or one printable line and exit 2.
tgboa_add_test(params_cli_test SOURCES app/params_cli_test.cpp LABELS cli)
add_dependencies(params_cli_test tgboa)
# `tgboa keygen`: key files for --srtp-key / --mavlink-key (mode, length, no accidental replacement).
tgboa_add_test(keygen_cli_test SOURCES app/keygen_cli_test.cpp LIBS tgboa_core LABELS cli)
add_dependencies(keygen_cli_test tgboa)
# The ingest -> pipeline adapter (src/sources) on a short recorded file.
tgboa_add_test(sources_test SOURCES sources/video_frame_source_test.cpp LIBS tgboa_sources LABELS unit)
tgboa_add_test(ingest_test SOURCES ingest/rtp_loopback_test.cpp ingest/file_source_test.cpp
               LIBS tgboa_ingest
               LABELS integration)
tgboa_add_test(integration_test SOURCES integration/live_pipeline_test.cpp LIBS tgboa_app_lib LABELS integration)
# Faults on loopback (a seeded relay): loss, jitter, garbage, resolution changes, unwritable telemetry.
tgboa_add_test(fault_test SOURCES integration/fault_test.cpp LIBS tgboa_app_lib nlohmann_json::nlohmann_json
               LABELS integration)
add_dependencies(fault_test tgboa)
# SRTP on loopback (srtpdec and its counters): right and wrong keys, plain RTP, replays, forged SSRCs, corruption, garbage.
tgboa_add_test(srtp_test SOURCES integration/srtp_test.cpp LIBS tgboa_app_lib nlohmann_json::nlohmann_json
               LABELS integration)
# tgboa live/send --srtp-key and pipelines/send-loopback.sh SRTP_KEY as processes; key files refused in one line.
tgboa_add_test(srtp_cli_test SOURCES app/srtp_cli_test.cpp LIBS tgboa_core nlohmann_json::nlohmann_json
               LABELS integration)
add_dependencies(srtp_cli_test tgboa)
tgboa_add_test(run_cli_test SOURCES app/run_cli_test.cpp LIBS nlohmann_json::nlohmann_json tgboa_test_support
               LABELS integration)
add_dependencies(run_cli_test tgboa)
# The bench module (src/bench): the stock chain, frames from the plan thread, the report, the probe client.
tgboa_add_test(bench_test SOURCES bench/stock_chain_test.cpp bench/pipeline_frame_test.cpp bench/path_report_test.cpp
               bench/alloc_probe_test.cpp LIBS tgboa_bench tgboa_alloc_counter LABELS unit)
tgboa_add_test(bench_cli_test SOURCES app/bench_cli_test.cpp LIBS nlohmann_json::nlohmann_json tgboa_test_support
               LABELS bench)
add_dependencies(bench_cli_test tgboa)
tgboa_add_test(world_test SOURCES world/obstacle_test.cpp world/world_file_test.cpp world/world_generator_test.cpp
               world/world_camera_test.cpp world/natural_render_test.cpp LIBS tgboa_world LABELS unit)
add_subdirectory(fuzz)
tgboa_add_test(demo_test SOURCES demo/flight_judge_test.cpp demo/world_stats_test.cpp demo/world_json_test.cpp
               demo/region_truth_test.cpp demo/sweep_test.cpp
               LIBS tgboa_demo LABELS unit)
# Closed-loop flights through the real pipeline (lock-step and RTP on loopback) and the demo CLI.
tgboa_add_test(demo_flight_test SOURCES demo/closed_loop_flight_test.cpp
               LIBS tgboa_app_lib nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(demo_flight_test tgboa)
# `tgboa demo --sweep`, its shards and `tgboa demo-merge` as processes on tiny worlds. Lock-step flights keep
# no real-time clock, so these need not run alone, and the TSan pass (pipeline|integration) has the threads already.
tgboa_add_test(demo_sweep_test SOURCES demo/sweep_cli_test.cpp LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS}
               LABELS cli)
add_dependencies(demo_sweep_test tgboa)
# `tgboa demo` tasks as a Slurm job array on a one-node cluster of its own (tools/slurm-cluster), each equal to
# the same command run directly, and a sweep's shards as an array merged by a dependent job, byte-equal to the
# sweep flown in one process; skipped (77) without Slurm and MUNGE. Serial: its tasks take both cores. Its own
# label keeps it out of the TSan pass (which selects pipeline|integration) and of tools/test's ASan pass
# (-LE slurm): its flights there prove nothing the other tests do not.
add_test(NAME SlurmArray.DemoTasksMatchDirectRuns
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo/slurm_array_test.sh $<TARGET_FILE:tgboa>)
set_tests_properties(SlurmArray.DemoTasksMatchDirectRuns PROPERTIES LABELS slurm SKIP_RETURN_CODE 77
                     TIMEOUT 240 RUN_SERIAL TRUE)
endif()  # NOT TGBOA_PURE_ONLY
# The MAVLink 2 codec (src/mavlink): CRC, messages (CRC_EXTRA from the XML rule), framing, the stream parser,
# signing. OpenSSL's libcrypto is the independent SHA-256 the signatures are checked against (tests only).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
tgboa_add_test(mavlink_codec_test SOURCES mavlink/codec_test.cpp mavlink/messages_test.cpp mavlink/signing_test.cpp
               LIBS tgboa_mavlink OpenSSL::Crypto LABELS unit)
if(NOT TGBOA_PURE_ONLY)
# The transports on loopback and a pseudo-terminal pair.
tgboa_add_test(mavlink_link_test SOURCES mavlink/link_test.cpp LIBS tgboa_mavlink_link LABELS unit)
# The codec against an independent MAVLink implementation: node-mavlink, pinned in tests/mavlink/peer
# (installed by tools/setup; a missing peer fails the test).
tgboa_add_test(mavlink_peer_test SOURCES mavlink/peer_interop_test.cpp
               LIBS tgboa_mavlink nlohmann_json::nlohmann_json tgboa_test_support LABELS integration)
add_dependencies(mavlink_peer_test tgboa)
# `tgboa sitl`'s simulated autopilot (src/sitl): modes, setpoints, commands, telemetry rates, NED at the edge.
tgboa_add_test(sitl_autopilot_test SOURCES sitl/autopilot_test.cpp LIBS tgboa_sitl_autopilot tgboa_alloc_counter
               LABELS unit)
# The MAVLink vehicle (src/autopilot): frame conversions, pose history, plans into setpoints, obstacle cells,
# and the vehicle itself against an autopilot on loopback.
tgboa_add_test(autopilot_test SOURCES autopilot/frames_test.cpp autopilot/plan_follower_test.cpp
               autopilot/mavlink_vehicle_test.cpp LIBS tgboa_autopilot LABELS pipeline)
# `tgboa sitl` as a process: this test is the ground station (MAVLink over udpout) and the video receiver (RTP).
tgboa_add_test(sitl_process_test SOURCES sitl/sitl_process_test.cpp
               LIBS tgboa_ingest tgboa_mavlink_link nlohmann_json::nlohmann_json tgboa_test_support LABELS integration)
add_dependencies(sitl_process_test tgboa)
# `tgboa live --mavlink` as a process against autopilot.mjs (node-mavlink) playing PX4 over UDP, clean and with bad input.
# Label interop, not integration: it checks PX4's real-time rules (no setpoint gap over 0.5 s, OFFBOARD
# within the run) on three processes, which ThreadSanitizer's slowdown breaks; it runs in the release and
# ASan passes, and the vehicle's threads are checked under TSan by autopilot_test (label pipeline).
tgboa_add_test(live_mavlink_test SOURCES autopilot/live_mavlink_test.cpp LIBS nlohmann_json::nlohmann_json tgboa_test_support LABELS interop)
add_dependencies(live_mavlink_test tgboa)
# The ground-station view (--view): overlay geometry, the plan thread's copy (no allocation, drops), a slow
# encoder against a lock-step replay, H.264 over RTP to a real receiver and packet by packet, and the CLI.
tgboa_add_test(view_test SOURCES view/ground_view_test.cpp
               LIBS tgboa_view tgboa_ingest tgboa_alloc_counter tgboa_test_support LABELS integration)
add_dependencies(view_test tgboa)

# Every binary of the threaded tests and the CLI they start (tools/test's TSan pass builds this target).
get_property(tgboa_threaded_tests GLOBAL PROPERTY TGBOA_THREADED_TESTS)
add_custom_target(threaded_tests DEPENDS ${tgboa_threaded_tests} tgboa)
endif()  # NOT TGBOA_PURE_ONLY
