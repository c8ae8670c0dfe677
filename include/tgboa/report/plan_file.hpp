#pragma once
// Reading back what `tgboa analyze --json` prints (analysis_json.hpp) as the
// plan the controller flies: the "trajectory" object's waypoints (offsets
// from its origin) and hold time, or a hold when nothing was selected.
// Missing waypoints or hold time come from the plan settings.

#include <nlohmann/json.hpp>
#include <string>

#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_plan.hpp"

namespace tgboa::report {

// The plan in one analysis object. Throws InputError "<name>: <what is wrong>".
[[nodiscard]] plan::ReferencePlan plan_from_analysis(const nlohmann::json& analysis, const plan::PlanParams& defaults,
                                                     const std::string& name);

// The plan of the first non-blank line of path (one JSON object per line).
// Throws InputError "<path>: <what is wrong>" (unreadable, not JSON, bad fields).
[[nodiscard]] plan::ReferencePlan read_plan_file(const std::string& path, const plan::PlanParams& defaults);

}  // namespace tgboa::report
