add_library(tgboa_core STATIC params.cpp latency_histogram.cpp printable.cpp key_file.cpp)
target_link_libraries(tgboa_core PUBLIC tgboa_options yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
