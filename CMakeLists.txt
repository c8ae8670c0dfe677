cmake_minimum_required(VERSION 3.25)
project(tgboa VERSION 0.1.0 DESCRIPTION "Trajectory generation based on object avoidance, real time" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Off for a user's own build (a compiler newer or older than CI's may warn where
# ours does not); the CMake presets, and so tools/test and CI, turn it on.
option(TGBOA_WERROR "Treat compiler warnings as errors (the presets and CI set it)" OFF)
option(TGBOA_BUILD_TESTS "Build the GoogleTest suite" ON)
# The libraries without I/O (core, vision, plan, dynamics, control, flight,
# the MAVLink codec) and their unit tests only: no GStreamer, libav, CLI11 or
# OpenCV beyond core and imgproc, so the preset aarch64 cross-builds it from a
# few arm64 -dev packages and runs its tests under qemu (docs/raspberry-pi.md).
option(TGBOA_PURE_ONLY "Build only the pure libraries and their unit tests" OFF)
include(CMakeDependentOption)
cmake_dependent_option(TGBOA_BUILD_BENCH "Build the Google Benchmark binaries" ON "NOT TGBOA_PURE_ONLY" OFF)
set(TGBOA_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address;undefined' or 'thread'")

if(TGBOA_PURE_ONLY)
  # OpenCV core and imgproc, and yaml-cpp, found without the CMake configs
  # that Debian's arm64 packages lack (the file says why); no CLI11.
  include(${PROJECT_SOURCE_DIR}/cmake/TgboaPureDeps.cmake)
else()
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

# Warnings and sanitizers apply to our own targets only, through this interface.
add_library(tgboa_options INTERFACE)
target_compile_options(tgboa_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                -Wcast-align -Wdouble-promotion)
if(TGBOA_WERROR)
  target_compile_options(tgboa_options INTERFACE -Werror)
endif()
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # A unity build (the sanitizer presets, for build time) includes each .cpp into one file, where GCC takes
  # a class of the .cpp holding a type of its anonymous namespace for a header's class that would.
  target_compile_options(tgboa_options INTERFACE -Wno-subobject-linkage)
endif()
if(TGBOA_SANITIZE)
  list(JOIN TGBOA_SANITIZE "," _san)
  target_compile_options(tgboa_options INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(tgboa_options INTERFACE -fsanitize=${_san})
  if("thread" IN_LIST TGBOA_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns that TSan does not model atomic_thread_fence, which moodycamel's
    # queues use; reports inside them are then judged against tests/tsan.supp.
    target_compile_options(tgboa_options INTERFACE -Wno-tsan)
  endif()
endif()
target_include_directories(tgboa_options INTERFACE ${PROJECT_SOURCE_DIR}/include)

add_subdirectory(src)

if(TGBOA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(TGBOA_BUILD_BENCH)
  if(NOT TGBOA_BUILD_TESTS)
    message(FATAL_ERROR "TGBOA_BUILD_BENCH needs TGBOA_BUILD_TESTS (the benchmarks share the test frame generators)")
  endif()
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
