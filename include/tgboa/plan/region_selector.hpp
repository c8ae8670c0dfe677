#pragma once
// Which free region to fly to. The paper does not say; this is the policy of
// docs/design.md, documented in docs/selection.md, deterministic:
//
//   cost_k = angle(v_k, goal)                                [rad]
//          + clearance_weight_rad * blocked_neighbours_k / neighbours_k
//          - hysteresis_rad        if k is the region currently flown
//
// The lowest cost wins; exact ties go to the lowest region id. The goal angle
// dominates with the default weights (0.05 rad each, ~3 degrees), clearance
// breaks near-ties towards open space, and hysteresis keeps the current
// choice unless another region is clearly better.

#include <Eigen/Core>
#include <array>

#include "tgboa/plan/plan_params.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::plan {

class RegionSelector {
 public:
  RegionSelector(const PlanParams& params, const vision::RegionGrid& grid);

  // Cost of every region for this occupancy (free or not); current_index is
  // the region flown now or -1. Returns the chosen index, -1 if none is free.
  int select(const vision::Occupancy& occupancy, const std::array<Eigen::Vector3d, vision::kMaxRegions>& targets_m,
             const Eigen::Vector3d& goal_direction, int current_index) noexcept;

  [[nodiscard]] double cost(int index) const noexcept { return cost_[static_cast<std::size_t>(index)]; }
  [[nodiscard]] double goal_angle_rad(int index) const noexcept { return angle_[static_cast<std::size_t>(index)]; }

 private:
  PlanParams params_;
  const vision::RegionGrid* grid_;
  std::array<double, vision::kMaxRegions> cost_{};
  std::array<double, vision::kMaxRegions> angle_{};
};

}  // namespace tgboa::plan
