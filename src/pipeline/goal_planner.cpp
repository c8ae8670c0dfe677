#include "tgboa/pipeline/goal_planner.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::pipeline {

namespace {

// The goal relative to the vehicle, in the level body frame (yaw removed).
Eigen::Vector3d goal_in_level_body(const Eigen::Vector3d& goal_world_m, const VehicleSnapshot& v) noexcept {
  const Eigen::Vector3d d = goal_world_m - v.p_world_m;
  const double c = std::cos(v.euler_rad.z());
  const double sn = std::sin(v.euler_rad.z());
  return {c * d.x() + sn * d.y(), -sn * d.x() + c * d.y(), d.z()};
}

// Closed-loop flight: a vector that would take the vehicle below the floor
// is levelled off at it (the camera does not see the ground).
Eigen::Vector3d above_floor(Eigen::Vector3d v, double altitude_m, double floor_m) noexcept {
  if (altitude_m + v.z() < floor_m) v.z() = floor_m - altitude_m;
  return v;
}

// The region the goal is seen in when it is within range_limit_m and in
// front; kMaxRegions when it is just behind (where the vehicle came from);
// -1 otherwise (too far, or outside the view).
int goal_region(const plan::TrajectoryPlanner& planner, const vision::RegionGrid& grid,
                const Eigen::Vector3d& goal_body, double range_limit_m) noexcept {
  const double range_m = goal_body.norm();
  if (range_m > range_limit_m) return -1;
  if (goal_body.x() <= 0.3) return vision::kMaxRegions;
  const Eigen::Vector2d px = planner.camera().project(goal_body);
  for (int i = 0; i < grid.region_count(); ++i) {
    const vision::PixelRect& r = grid.region(i).rect;
    if (px.x() >= r.x_px && px.x() < r.x_px + r.width_px && px.y() >= r.y_px && px.y() < r.y_px + r.height_px) {
      return i;
    }
  }
  return -1;
}

}  // namespace

GoalPlanner::GoalPlanner(const PipelineParams& pipeline, const plan::PlanParams& plan, int forced_region_id,
                         const Eigen::Vector3d& goal_world_m) noexcept
    : policy_(pipeline.replan_confirm_frames, pipeline.replan == ReplanMode::kBetter,
              static_cast<std::int64_t>(pipeline.better_dwell_s * 1e9)),
      forced_region_id_(forced_region_id),
      goal_world_m_(goal_world_m),
      waypoint_count_(plan.waypoint_count),
      hold_s_(plan.hold_s),
      min_altitude_m_(pipeline.min_altitude_m),
      final_approach_m_(pipeline.final_approach_m),
      escape_backoff_m_(pipeline.escape_backoff_m),
      escape_climb_m_(pipeline.escape_climb_m),
      escape_after_ns_(static_cast<std::int64_t>(pipeline.escape_after_s * 1e9)) {}

GoalPlanner::Decision GoalPlanner::update(const vision::Occupancy& occupancy, plan::TrajectoryPlanner& planner,
                                          const vision::RegionGrid& grid,
                                          const std::optional<VehicleSnapshot>& vehicle,
                                          std::int64_t pts_ns) noexcept {
  const bool aim = vehicle.has_value();
  Eigen::Vector3d goal_body = Eigen::Vector3d::Zero();
  double altitude_m = 0.0;
  const vision::Occupancy* usable = &occupancy;
  if (aim) {
    goal_body = goal_in_level_body(goal_world_m_, *vehicle);
    altitude_m = vehicle->p_world_m.z();
    planner.set_goal_direction(goal_body);
    // Floor masking. The caller's occupancy (what vision saw, for the frame
    // record) is left untouched: the masked copy is ours.
    usable_ = occupancy;
    for (int i = 0; i < usable_.region_count; ++i) {
      if (usable_.is_free(i) && altitude_m + planner.target_m(i).z() < min_altitude_m_) {
        usable_.free[static_cast<std::size_t>(i)] = false;
        --usable_.free_count;
      }
    }
    usable = &usable_;
  }
  const plan::Plan choice = planner.plan(*usable, Eigen::Vector3d::Zero(), forced_region_id_, policy_.current_index());
  const ReplanPolicy::Decision d = policy_.update(*usable, choice.selected_index, pts_ns);

  Decision out;
  out.flown_region = d.flown_index + 1;
  out.switched = d.switched;
  out.selected_region = choice.kind == plan::PlanKind::kGo ? choice.selected_id() : 0;

  const int goal_index = aim ? goal_region(planner, grid, goal_body, final_approach_m_) : -1;
  const bool final_approach = goal_index >= 0 && (goal_index >= vision::kMaxRegions || usable->is_free(goal_index));
  if (final_approach) {
    // Just behind, the goal is in no region: report the flown one (R1 when
    // holding), so the controller sees a trajectory, not a hold.
    if (goal_index < vision::kMaxRegions) out.flown_region = goal_index + 1;
    if (out.flown_region <= 0) out.flown_region = 1;
    out.restart = !approaching_;
    out.plan = plan::ReferencePlan::from_vector(above_floor(goal_body, altitude_m, min_altitude_m_), waypoint_count_,
                                                hold_s_, out.flown_region);
    approaching_ = true;
    blocked_ = false;
  } else if (d.flown_index >= 0) {
    approaching_ = false;
    Eigen::Vector3d vector_m = planner.target_m(d.flown_index);
    // Not below 0.5 m: a goal level with or behind the vehicle (but out of
    // approach range) must not turn the vector round or shrink it to nothing.
    if (aim && goal_body.x() < vector_m.x()) vector_m *= std::max(goal_body.x(), 0.5) / vector_m.x();
    out.plan = plan::ReferencePlan::from_vector(vector_m, waypoint_count_, hold_s_, d.flown_index + 1);
    blocked_ = false;
  } else {
    approaching_ = false;
    out.plan = plan::ReferencePlan::hold();
    if (!blocked_) {
      blocked_ = true;
      blocked_since_pts_ns_ = pts_ns;
    } else if (escape_after_ns_ > 0 && pts_ns - blocked_since_pts_ns_ >= escape_after_ns_) {
      // Stream time, not wall time, so a replay escapes on the same frame every run.
      out.escape = true;
      out.plan =
          plan::ReferencePlan::from_vector(Eigen::Vector3d(-escape_backoff_m_, 0.0, escape_climb_m_), 1, hold_s_, 0);
      blocked_since_pts_ns_ = pts_ns;
    }
  }
  return out;
}

}  // namespace tgboa::pipeline
