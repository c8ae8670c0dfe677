# Fuzz targets (libFuzzer). Each target is one source file defining
# LLVMFuzzerTestOneInput, with its corpus in corpus/<name>/ (seeds and every
# crash input found, kept as regression tests).
#   - fuzz preset (clang, TGBOA_FUZZ=ON): fuzz_<name>, a libFuzzer binary
#     (tools/test runs each for a bounded time).
#   - every other build: fuzz_replay_<name>, which runs the target over its
#     corpus, registered as the ctest test fuzz_corpus_<name> (label fuzz).
# Adding a target is one line: tgboa_add_fuzz_target(<name> <source> <libs...>).
option(TGBOA_FUZZ "Build the libFuzzer binaries (clang, -fsanitize=fuzzer)" OFF)

if(TGBOA_FUZZ)
  add_custom_target(fuzz_all)  # what the fuzz build preset builds
endif()

function(tgboa_add_fuzz_target name source)
  if(TGBOA_FUZZ)
    add_executable(fuzz_${name} ${source})
    add_dependencies(fuzz_all fuzz_${name})
    target_link_libraries(fuzz_${name} PRIVATE ${ARGN} tgboa_options)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_replay_${name} ${source} replay_corpus_main.cpp)
    target_link_libraries(fuzz_replay_${name} PRIVATE ${ARGN} tgboa_options)
    add_test(NAME fuzz_corpus_${name}
             COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
endfunction()

tgboa_add_fuzz_target(frame_analysis fuzz_frame_analysis.cpp tgboa_plan)
tgboa_add_fuzz_target(mavlink_parser fuzz_mavlink_parser.cpp tgboa_mavlink)
# The profile reader without the rest of the CLI (a smaller instrumented build).
tgboa_add_fuzz_target(profile "fuzz_profile.cpp;${PROJECT_SOURCE_DIR}/src/app/profile.cpp" tgboa_pipeline tgboa_world
                      tgboa_sitl_autopilot)
tgboa_add_fuzz_target(world_file fuzz_world_file.cpp tgboa_world)
