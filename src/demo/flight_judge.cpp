#include "tgboa/demo/flight_judge.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::demo {

std::string FlightOutcome::end_reason() const {
  if (diverged) return "diverged";
  if (collided) return "collision";
  if (reached) return "goal";
  if (timed_out) return "time limit";
  return "stopped";
}

FlightJudge::FlightJudge(const world::World& world, double drone_radius_m, double goal_radius_m, double time_limit_s)
    : world_(&world), radius_m_(drone_radius_m), goal_radius_m_(goal_radius_m), time_limit_s_(time_limit_s) {
  outcome_.final_position_m = world.start_m;
  outcome_.final_distance_m = (world.goal_m - world.start_m).norm();
}

bool FlightJudge::update(double t_s, const Eigen::Vector3d& p_world_m) noexcept {
  if (over_) return true;
  ++outcome_.samples;
  outcome_.flight_time_s = t_s;
  if (!p_world_m.allFinite()) {
    outcome_.diverged = true;
    over_ = true;
    return true;
  }
  if (started_) {
    outcome_.path_length_m += (p_world_m - last_m_).norm();
    if (world::segment_collides(*world_, last_m_, p_world_m, radius_m_)) outcome_.collided = true;
  } else if (world::collides(*world_, p_world_m, radius_m_)) {
    outcome_.collided = true;
  }
  started_ = true;
  last_m_ = p_world_m;
  outcome_.final_position_m = p_world_m;
  outcome_.min_clearance_m = std::min(outcome_.min_clearance_m, world::clearance_m(*world_, p_world_m) - radius_m_);
  if (outcome_.collided) outcome_.min_clearance_m = std::min(outcome_.min_clearance_m, 0.0);
  outcome_.final_distance_m = (world_->goal_m - p_world_m).norm();
  if (!outcome_.collided && outcome_.final_distance_m <= goal_radius_m_) {
    outcome_.reached = true;
    outcome_.time_to_goal_s = t_s;
  }
  if (t_s >= time_limit_s_ && !outcome_.reached) outcome_.timed_out = true;
  over_ = outcome_.collided || outcome_.reached || outcome_.timed_out;
  return over_;
}

double default_time_limit_s(const world::World& world, double cruise_speed_m_s) noexcept {
  const double straight_s = (world.goal_m - world.start_m).norm() / std::max(cruise_speed_m_s, 0.05);
  return 3.0 * straight_s + 20.0;
}

}  // namespace tgboa::demo
