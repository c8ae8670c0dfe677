# One static library per module; app/ holds the CLI and links them all.
if(TGBOA_PURE_ONLY)
  # The pure modules, in dependency order: no GStreamer, no OpenCV beyond
  # core and imgproc, no threads of their own (src/mavlink's byte
  # transports come along: POSIX only, no pure test uses them).
  add_subdirectory(core)
  add_subdirectory(mavlink)
  add_subdirectory(vision)
  add_subdirectory(dynamics)
  add_subdirectory(control)
  add_subdirectory(plan)
  add_subdirectory(flight)
  # Of src/bench (whose tgboa_bench needs the whole pipeline), the two
  # pieces the pure libraries' tests link: the stock OpenCV chain the vision
  # kernels are checked against, under the name the vision tests use, and
  # the counting allocator. The same sources as src/bench/CMakeLists.txt's.
  add_library(tgboa_bench STATIC bench/stock_chain.cpp)
  target_link_libraries(tgboa_bench PUBLIC tgboa_vision ${OpenCV_LIBS})
  target_include_directories(tgboa_bench PUBLIC ${OpenCV_INCLUDE_DIRS})
  add_library(tgboa_alloc_counter STATIC bench/alloc_counter.cpp)
  target_link_libraries(tgboa_alloc_counter PUBLIC tgboa_options)
  return()
endif()
add_subdirectory(core)
add_subdirectory(mavlink)
add_subdirectory(vision)
add_subdirectory(ingest)
add_subdirectory(dynamics)
add_subdirectory(control)
add_subdirectory(plan)
add_subdirectory(report)
add_subdirectory(flight)
add_subdirectory(scene)
add_subdirectory(world)
add_subdirectory(pipeline)
add_subdirectory(view)
add_subdirectory(sources)
add_subdirectory(autopilot)
add_subdirectory(demo)
add_subdirectory(sitl)
add_subdirectory(bench)
add_subdirectory(app)
