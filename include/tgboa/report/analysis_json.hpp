#pragma once
// One frame's analysis as the JSON object `tgboa analyze --json` prints (one
// per line): image, threshold, kept objects, the 13 regions, the trajectory
// table (Tables 3-5), the selection and the stage timings. plan_file.hpp
// reads it back.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "tgboa/plan/frame_analyzer.hpp"

namespace tgboa::report {

// [x, y, z]
[[nodiscard]] nlohmann::json vec_json(const Eigen::Vector3d& v);

// analysis is analyzer's latest result for the width_px x height_px image at image_path.
[[nodiscard]] nlohmann::json analysis_json(const std::string& image_path, int width_px, int height_px,
                                           const plan::FrameAnalyzer& analyzer, const plan::FrameAnalysis& analysis);

}  // namespace tgboa::report
