#include <algorithm>
#include <Eigen/Geometry>
#include <cmath>

#include "tgboa/plan/plan.hpp"
#include "tgboa/plan/region_selector.hpp"

namespace tgboa::plan {

const char* to_string(SelectionReason reason) noexcept {
  switch (reason) {
    case SelectionReason::kPolicy: return "policy";
    case SelectionReason::kForced: return "forced";
    case SelectionReason::kForcedBlocked: return "forced_region_blocked";
    case SelectionReason::kNoFreeRegion: return "no_free_region";
  }
  return "unknown";
}

RegionSelector::RegionSelector(const PlanParams& params, const vision::RegionGrid& grid)
    : params_(params), grid_(&grid) {}

int RegionSelector::select(const vision::Occupancy& occupancy,
                           const std::array<Eigen::Vector3d, vision::kMaxRegions>& targets_m,
                           const Eigen::Vector3d& goal_direction, int current_index) noexcept {
  const double goal_norm = goal_direction.norm();
  int best = -1;
  double best_cost = 0.0;
  for (int i = 0; i < occupancy.region_count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d& v = targets_m[k];
    // atan2 of |a x b| and a.b is accurate near 0 where acos is not.
    const double angle = std::atan2(v.cross(goal_direction).norm(), v.dot(goal_direction));
    const auto& nb = grid_->neighbours(i);
    int blocked = 0;
    for (const int n : nb) blocked += occupancy.is_free(n) ? 0 : 1;
    const double blocked_fraction = nb.empty() ? 0.0 : static_cast<double>(blocked) / static_cast<double>(nb.size());
    double c = angle + params_.clearance_weight_rad * blocked_fraction;
    if (i == current_index) c -= params_.hysteresis_rad;
    angle_[k] = goal_norm > 0.0 ? angle : 0.0;
    cost_[k] = c;
    if (!occupancy.is_free(i)) continue;
    // Strictly lower wins, so exact ties keep the lower index.
    if (best < 0 || c < best_cost) {
      best = i;
      best_cost = c;
    }
  }
  return best;
}

}  // namespace tgboa::plan
