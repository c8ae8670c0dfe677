#include "tgboa/demo/flight_judge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tgboa::demo {

namespace {

// The obstacle nearest to p (smallest signed distance), -1 for none.
int nearest_obstacle(const world::World& w, const Eigen::Vector3d& p) noexcept {
  int best = -1;
  double best_m = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    const double d_m = w.obstacles[i].signed_distance_m(p);
    if (d_m < best_m) {
      best_m = d_m;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// The obstacle the sphere swept from a to b touches first. The same sphere
// tracing as world::segment_collides (same steps, same points), so it stops
// where that one decided there was a collision; should a graze have gone the
// other way here, the obstacle nearest to the end point is the one.
int first_contact(const world::World& w, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  double radius_m) noexcept {
  const Eigen::Vector3d d = b - a;
  const double length_m = d.norm();
  if (!std::isfinite(length_m)) return nearest_obstacle(w, a);
  const double min_step_m = std::max(1e-4, 1e-6 * length_m);
  double t_m = 0.0;
  for (;;) {
    const Eigen::Vector3d p = length_m > 0.0 ? Eigen::Vector3d(a + d * (t_m / length_m)) : a;
    const double c_m = world::clearance_m(w, p);
    if (c_m < radius_m) return nearest_obstacle(w, p);
    if (t_m >= length_m) return nearest_obstacle(w, b);
    t_m = std::min(length_m, t_m + std::max(c_m - radius_m, min_step_m));
  }
}

}  // namespace

const char* to_string(ObstacleSight sight) noexcept {
  switch (sight) {
    case ObstacleSight::kUnknown: return "unknown";
    case ObstacleSight::kNeverInView: return "never_in_view";
    case ObstacleSight::kNotBlocked: return "not_blocked";
    case ObstacleSight::kBlocked: return "blocked";
  }
  return "unknown";
}

const char* to_string(FailureCause cause) noexcept {
  switch (cause) {
    case FailureCause::kNone: return "none";
    case FailureCause::kCollisionSeen: return "collision_seen";
    case FailureCause::kCollisionUnseen: return "collision_unseen";
    case FailureCause::kCollision: return "collision";
    case FailureCause::kTimeoutHolding: return "timeout_holding";
    case FailureCause::kTimeoutMoving: return "timeout_moving";
    case FailureCause::kDiverged: return "diverged";
    case FailureCause::kError: return "error";
  }
  return "error";
}

FailureCause failure_cause(const FlightOutcome& o, bool run_error) noexcept {
  if (o.success()) return FailureCause::kNone;
  if (run_error) return FailureCause::kError;
  if (o.diverged) return FailureCause::kDiverged;
  if (o.collided) {
    switch (o.collided_sight) {
      case ObstacleSight::kBlocked: return FailureCause::kCollisionSeen;
      case ObstacleSight::kNeverInView:
      case ObstacleSight::kNotBlocked: return FailureCause::kCollisionUnseen;
      case ObstacleSight::kUnknown: return FailureCause::kCollision;
    }
  }
  if (o.timed_out) return o.held_at_end ? FailureCause::kTimeoutHolding : FailureCause::kTimeoutMoving;
  return FailureCause::kError;
}

bool holding_for_lack_of_free_region(std::string_view flight_mode) noexcept {
  return flight_mode == "holding" || flight_mode == "escaping";
}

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
    if (world::segment_collides(*world_, last_m_, p_world_m, radius_m_)) {
      outcome_.collided = true;
      outcome_.collided_obstacle = first_contact(*world_, last_m_, p_world_m, radius_m_);
    }
  } else if (world::collides(*world_, p_world_m, radius_m_)) {
    outcome_.collided = true;
    outcome_.collided_obstacle = nearest_obstacle(*world_, p_world_m);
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
