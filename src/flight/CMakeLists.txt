add_library(tgboa_flight STATIC closed_loop.cpp)
target_link_libraries(tgboa_flight PUBLIC tgboa_plan tgboa_control tgboa_dynamics)
# The off-line flight (flight/fly.hpp is header-only), the controller CSV
# schema shared with the pipeline's control.csv, and `tgboa simulate` as a call.
target_sources(tgboa_flight PRIVATE control_csv.cpp simulation.cpp)
target_link_libraries(tgboa_flight PUBLIC fmt::fmt nlohmann_json::nlohmann_json)
