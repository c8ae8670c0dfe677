#pragma once
// The JSON spellings of values the demo's documents share (worlds.json,
// sweep.json, the world files): one definition, so every document writes a
// vector and a missing number the same way. Private to src/demo.

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>

namespace tgboa::demo::detail {

// [x, y, z].
inline nlohmann::json vec_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// A number, or null where it is not finite (no flight, no sample): JSON has no NaN.
inline nlohmann::json nullable_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace tgboa::demo::detail
