# The ingest layer: the only GStreamer user. GStreamer is PRIVATE so its
# headers never reach other modules (the public headers use pimpl).
find_package(PkgConfig REQUIRED)
pkg_check_modules(GST REQUIRED IMPORTED_TARGET GLOBAL gstreamer-1.0 gstreamer-app-1.0 gstreamer-video-1.0
                  gstreamer-rtp-1.0)

add_library(tgboa_ingest STATIC gst_support.cpp video_source.cpp rtp_sender.cpp)
target_link_libraries(tgboa_ingest PUBLIC tgboa_core PRIVATE PkgConfig::GST)
# For `tgboa bench`: the seeded recording (VideoFileWriter), the stock BGR decode path (BgrFileDecoder) and
# the decoder-alone reference (decode_only).
target_sources(tgboa_ingest PRIVATE video_file_writer.cpp bgr_file_decoder.cpp decode_only.cpp)
