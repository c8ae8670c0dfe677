# The MAVLink 2 codec (crc, messages, framing, the stream parser, signing):
# no threads, no GStreamer; the standard library and libsodium's SHA-256
# (Debian's libsodium-dev, for every architecture Debian builds).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(tgboa_mavlink STATIC codec.cpp messages.cpp signing.cpp)
target_link_libraries(tgboa_mavlink PUBLIC tgboa_options PRIVATE PkgConfig::SODIUM)
# The byte transports (udpin, udpout, serial): POSIX sockets and termios.
add_library(tgboa_mavlink_link STATIC link.cpp)
target_link_libraries(tgboa_mavlink_link PUBLIC tgboa_mavlink tgboa_core)
