# The MAVLink 2 codec (crc, messages, framing, the stream parser): no threads,
# no GStreamer, nothing but the standard library, so it builds and is tested
# for every target the pure libraries are (aarch64 included).
add_library(tgboa_mavlink STATIC codec.cpp messages.cpp)
target_link_libraries(tgboa_mavlink PUBLIC tgboa_options)
# The byte transports (udpin, udpout, serial): POSIX sockets and termios.
add_library(tgboa_mavlink_link STATIC link.cpp)
target_link_libraries(tgboa_mavlink_link PUBLIC tgboa_mavlink tgboa_core)
