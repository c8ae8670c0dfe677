#pragma once
// Referees one closed-loop flight: fed the vehicle's position at every
// camera frame (or control step), it tracks collisions (the vehicle is a
// sphere; the path between two samples is swept, so a thin pole is never
// jumped over), the minimum clearance, the path length, and whether and when
// the goal was reached. Plain single-threaded class; owned by whoever
// samples the pose.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>

#include "tgboa/world/world.hpp"

namespace tgboa::demo {

struct FlightOutcome {
  bool reached = false;    // within goal_radius_m of the goal, no collision before
  bool collided = false;
  bool timed_out = false;
  bool diverged = false;   // non-finite state
  double time_to_goal_s = std::numeric_limits<double>::quiet_NaN();
  double flight_time_s = 0.0;
  double min_clearance_m = std::numeric_limits<double>::infinity();  // vehicle surface to nearest obstacle
  double path_length_m = 0.0;
  double final_distance_m = 0.0;
  Eigen::Vector3d final_position_m = Eigen::Vector3d::Zero();
  std::uint64_t samples = 0;

  [[nodiscard]] bool success() const noexcept { return reached && !collided; }
  [[nodiscard]] std::string end_reason() const;
};

class FlightJudge {
 public:
  FlightJudge(const world::World& world, double drone_radius_m, double goal_radius_m, double time_limit_s);

  // The vehicle is at p_world_m at simulated time t_s. Returns true once the
  // flight is over (goal reached, collision, time limit, divergence); later
  // calls change nothing.
  bool update(double t_s, const Eigen::Vector3d& p_world_m) noexcept;

  [[nodiscard]] bool over() const noexcept { return over_; }
  [[nodiscard]] const FlightOutcome& outcome() const noexcept { return outcome_; }
  [[nodiscard]] double distance_to_goal_m() const noexcept { return outcome_.final_distance_m; }

 private:
  const world::World* world_;
  double radius_m_;
  double goal_radius_m_;
  double time_limit_s_;
  bool started_ = false;
  bool over_ = false;
  Eigen::Vector3d last_m_ = Eigen::Vector3d::Zero();
  FlightOutcome outcome_;
};

// The default time limit of a world: 3 x its straight-line time at
// cruise_speed_m_s, plus 20 s (take-off, detours, the approach).
[[nodiscard]] double default_time_limit_s(const world::World& world, double cruise_speed_m_s) noexcept;

}  // namespace tgboa::demo
