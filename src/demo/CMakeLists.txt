# Closed-loop flight through a simulated world (tgboa demo): the
# world camera as a pipeline source (lock-step) or an RTP stream, the flight
# referee, the annotated camera video and the no-avoidance baseline.
add_library(tgboa_demo STATIC flight_judge.cpp camera_video.cpp world_frame_source.cpp demo_runner.cpp
            region_truth.cpp)
target_link_libraries(tgboa_demo PUBLIC tgboa_world tgboa_vision_cv tgboa_pipeline tgboa_ingest tgboa_flight tgboa_options
                      fmt::fmt)
# What `tgboa demo` reports: world.json, and the one- and many-world statistics.
target_sources(tgboa_demo PRIVATE world_json.cpp world_stats.cpp)
# `tgboa demo --sweep` and `tgboa demo-merge`: the sweep's spec, shards and merge, sweep.json, the table, and
# the heat maps (OpenCV: imgproc draws, imgcodecs writes the PNG).
target_sources(tgboa_demo PRIVATE sweep.cpp sweep_heatmap.cpp)
