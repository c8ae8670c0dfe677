# The third-party libraries of the pure-only build (TGBOA_PURE_ONLY) that
# it does not take from find_package():
#
# OpenCV: core and imgproc only (the vision tests' stock chain). Debian ships
# OpenCVConfig.cmake in libopencv-dev alone, which for arm64 pulls in every
# module with its GUI, video and codec dependencies; the per-module -dev
# packages (libopencv-core-dev, libopencv-imgproc-dev) carry the libraries and
# headers without it. Sets OpenCV_LIBS (imported targets, whose headers are
# then system headers, as the config's are: ours compile with -Werror, and
# OpenCV's own headers warn under C++20) and OpenCV_INCLUDE_DIRS as the config
# does, so the libraries' CMakeLists read the same variables.
#
# yaml-cpp: its CMake config when there is one (a native build), else the
# library found by name. Debian 12's libyaml-cpp-dev is not Multi-Arch: same
# (installing the :arm64 one removes the host's), so a cross build on a
# machine that also builds natively has only the arm64 runtime package
# (libyaml-cpp0.7, the versioned file alone) and the host's headers, which
# are the same for every architecture.
find_path(TGBOA_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(OpenCV_INCLUDE_DIRS ${TGBOA_OPENCV_INCLUDE_DIR})
set(OpenCV_LIBS "")
foreach(module imgproc core)  # imgproc needs core
  find_library(TGBOA_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(tgboa_opencv_${module} UNKNOWN IMPORTED)
  set_target_properties(tgboa_opencv_${module} PROPERTIES IMPORTED_LOCATION ${TGBOA_OPENCV_${module}_LIBRARY}
                                                          INTERFACE_INCLUDE_DIRECTORIES ${TGBOA_OPENCV_INCLUDE_DIR})
  list(APPEND OpenCV_LIBS tgboa_opencv_${module})
endforeach()
target_link_libraries(tgboa_opencv_imgproc INTERFACE tgboa_opencv_core)

find_package(yaml-cpp CONFIG QUIET)
if(NOT TARGET yaml-cpp)
  find_path(TGBOA_YAML_CPP_INCLUDE_DIR yaml-cpp/yaml.h REQUIRED)
  find_library(TGBOA_YAML_CPP_LIBRARY NAMES yaml-cpp libyaml-cpp.so.0.8 libyaml-cpp.so.0.7 REQUIRED)
  add_library(yaml-cpp UNKNOWN IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION ${TGBOA_YAML_CPP_LIBRARY}
                                             INTERFACE_INCLUDE_DIRECTORIES ${TGBOA_YAML_CPP_INCLUDE_DIR})
endif()
