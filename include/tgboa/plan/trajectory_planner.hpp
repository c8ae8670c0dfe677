#pragma once
// Trajectory generation (paper 2.3) for one frame's occupancy: the target
// point of every region through the camera model, the selector's choice,
// and the straight trajectory to it discretised for the controller.
// Not thread-safe: one instance, owned by the plan stage.

#include <Eigen/Core>
#include <array>

#include "tgboa/plan/camera_model.hpp"
#include "tgboa/plan/plan.hpp"
#include "tgboa/plan/region_selector.hpp"

namespace tgboa::plan {

class TrajectoryPlanner {
 public:
  // grid must outlive the planner.
  TrajectoryPlanner(const PlanParams& params, const CameraParams& camera, const vision::RegionGrid& grid);

  // origin_m is P_c; forced_region_id > 0 reproduces a hand-picked run
  // (--select K); current_index is the region flown now (for hysteresis).
  [[nodiscard]] Plan plan(const vision::Occupancy& occupancy, const Eigen::Vector3d& origin_m, int forced_region_id,
                          int current_index) noexcept;

  // Where the goal is now, in the level body frame (closed-loop flight: the
  // vehicle moves, so the direction changes); a zero vector is ignored.
  void set_goal_direction(const Eigen::Vector3d& goal_body) noexcept {
    if (goal_body.squaredNorm() > 1e-18) goal_direction_ = goal_body;
  }

  // The straight trajectory to any region (free or not), for reports.
  [[nodiscard]] LineTrajectory trajectory_to(int index, const Eigen::Vector3d& origin_m) const noexcept;

  [[nodiscard]] const Eigen::Vector3d& target_m(int index) const noexcept {
    return targets_m_[static_cast<std::size_t>(index)];
  }
  [[nodiscard]] const RegionSelector& selector() const noexcept { return selector_; }
  [[nodiscard]] const CameraModel& camera() const noexcept { return camera_; }

 private:
  PlanParams params_;
  CameraModel camera_;
  const vision::RegionGrid* grid_;
  RegionSelector selector_;
  Eigen::Vector3d goal_direction_;
  std::array<Eigen::Vector3d, vision::kMaxRegions> targets_m_{};
};

}  // namespace tgboa::plan
