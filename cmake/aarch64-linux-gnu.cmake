# Cross-compiling for 64-bit ARM Linux (Raspberry Pi 4/5, Jetson) with
# Debian's cross toolchain (g++-aarch64-linux-gnu) against Debian multiarch
# :arm64 packages (dpkg --add-architecture arm64; tools/setup installs them).
# The preset aarch64 uses it; tests run under qemu-user.
#
# Multiarch, not a sysroot: the arm64 libraries live beside the host's, in
# /usr/lib/aarch64-linux-gnu, with the shared headers in /usr/include. So the
# find root stays "/" and the architecture directory is what keeps the host's
# (x86_64) libraries and package configs out of every search: CMake looks in
# <prefix>/lib/<CMAKE_LIBRARY_ARCHITECTURE> and the arch-independent
# directories only, never in /usr/lib/x86_64-linux-gnu.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# /usr/aarch64-linux-gnu holds the cross glibc and libstdc++ (the compiler
# finds those itself); "/" is the multiarch tree. Programs (pkg-config,
# protoc...) are the build machine's; libraries, headers and package configs
# only ever the target's.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg_check_modules (libsodium, and GStreamer in a full build) with the
# build machine's pkg-config: only the target's .pc files. Debian's
# pkgconf has no aarch64-linux-gnu-pkg-config wrapper unless
# crossbuild-essential-arm64 is installed, so set its search path instead.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")

# add_test and gtest_discover_tests run every test binary through this, so
# ctest on the build machine runs the arm64 tests. No -L prefix: the arm64
# dynamic loader and libc are the multiarch libc6:arm64 (/lib/ld-linux-
# aarch64.so.1, /usr/lib/aarch64-linux-gnu), the same tree the other arm64
# libraries come from. With -L at the cross toolchain's own glibc
# (/usr/aarch64-linux-gnu) instead, Debian 12's qemu 7.2 spins for ever in
# a program's first pthread_join (a two-line std::thread program shows it).
# qemu's default CPU model ("max") has NEON, SVE and SVE2, so the vision
# tests check every Arm target Highway compiles against the others.
find_program(TGBOA_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${TGBOA_QEMU_AARCH64})
