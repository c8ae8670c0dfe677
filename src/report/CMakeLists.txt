# The report of `tgboa analyze` and its readers: the text and JSON of one
# frame's analysis, the annotated frame, still-image loading, and the plan
# file reader of `tgboa simulate --plan`. Off the hot path; OpenCV for images.
add_library(tgboa_report STATIC gray_image.cpp overlay.cpp analysis_json.cpp analysis_text.cpp plan_file.cpp
                                analyze_run.cpp)
target_link_libraries(tgboa_report PUBLIC tgboa_plan tgboa_vision_cv nlohmann_json::nlohmann_json fmt::fmt
                                          ${OpenCV_LIBS})
target_include_directories(tgboa_report PUBLIC ${OpenCV_INCLUDE_DIRS})
