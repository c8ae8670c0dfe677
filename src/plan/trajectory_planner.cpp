#include "tgboa/plan/trajectory_planner.hpp"

namespace tgboa::plan {

TrajectoryPlanner::TrajectoryPlanner(const PlanParams& params, const CameraParams& camera,
                                     const vision::RegionGrid& grid)
    : params_(params),
      camera_(camera, grid.width_px(), grid.height_px()),
      grid_(&grid),
      selector_(params, grid),
      goal_direction_(params.goal_direction[0], params.goal_direction[1], params.goal_direction[2]) {
  for (int i = 0; i < grid.region_count(); ++i) {
    const vision::Region& r = grid.region(i);
    targets_m_[static_cast<std::size_t>(i)] = camera_.target_point(r.centre_u_px, r.centre_v_px, params_.distance_m);
  }
}

LineTrajectory TrajectoryPlanner::trajectory_to(int index, const Eigen::Vector3d& origin_m) const noexcept {
  return make_line_trajectory(index + 1, origin_m, targets_m_[static_cast<std::size_t>(index)], params_.waypoint_count,
                              params_.hold_s);
}

Plan TrajectoryPlanner::plan(const vision::Occupancy& occupancy, const Eigen::Vector3d& origin_m,
                             int forced_region_id, int current_index) noexcept {
  Plan p;
  const int chosen = selector_.select(occupancy, targets_m_, goal_direction_, current_index);
  int index = chosen;
  p.reason = SelectionReason::kPolicy;
  if (forced_region_id > 0) {
    const int forced = forced_region_id - 1;
    if (forced < occupancy.region_count && occupancy.is_free(forced)) {
      index = forced;
      p.reason = SelectionReason::kForced;
    } else {
      index = -1;
      p.reason = SelectionReason::kForcedBlocked;
    }
  } else if (chosen < 0) {
    p.reason = SelectionReason::kNoFreeRegion;
  }
  if (index < 0) {
    p.kind = PlanKind::kHold;
    p.selected_index = -1;
    p.trajectory = make_line_trajectory(0, origin_m, Eigen::Vector3d::Zero(), 1, params_.hold_s);
    return p;
  }
  p.kind = PlanKind::kGo;
  p.selected_index = index;
  p.cost = selector_.cost(index);
  p.trajectory = trajectory_to(index, origin_m);
  return p;
}

}  // namespace tgboa::plan
