# The ground-station view (tgboa live/replay --view udpout://HOST:PORT): the
# decided frames annotated and sent as H.264 over RTP from a thread of its
# own, fed by the plan thread through a FrameObserver that only copies.
add_library(tgboa_view STATIC ground_view.cpp view_overlay.cpp rtp_view_sink.cpp)
target_link_libraries(tgboa_view PUBLIC tgboa_pipeline tgboa_ingest tgboa_vision tgboa_mavlink_link fmt::fmt
                                        ${OpenCV_LIBS})
target_include_directories(tgboa_view PUBLIC ${OpenCV_INCLUDE_DIRS})
