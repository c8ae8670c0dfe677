# Frame-source adapters: ingest (GStreamer decode) as pipeline::FrameSource.
# ingest and pipeline do not depend on each other; this module joins them.
add_library(tgboa_sources STATIC video_frame_source.cpp)
target_link_libraries(tgboa_sources PUBLIC tgboa_ingest tgboa_pipeline)
