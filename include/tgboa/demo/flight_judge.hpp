#pragma once
// Referees one closed-loop flight: fed the vehicle's position at every
// camera frame (or control step), it tracks collisions (the vehicle is a
// sphere; the path between two samples is swept, so a thin pole is never
// jumped over), the minimum clearance, the path length, and whether and when
// the goal was reached, and which obstacle a collision hit. Plain
// single-threaded class; owned by whoever samples the pose.
//
// Also the failure causes of a flight (failure_cause()): one per failed
// flight, from the judge's outcome plus what the pipeline reported about it
// (the seen tracking of demo::RegionTruth, the flight mode at the end).

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "tgboa/world/world.hpp"

namespace tgboa::demo {

// What the pipeline had made of the obstacle a flight hit, from the camera's
// truth (demo::RegionTruth; direct transport only, kUnknown elsewhere).
enum class ObstacleSight : std::uint8_t {
  kUnknown,      // no truth to tell (rtp, mavlink), or the truth was incomplete for it
  kNeverInView,  // never in the truth of a scored frame: out of view, hidden or below the minimum area
  kNotBlocked,   // in view, but the pipeline never blocked a region it occupied: a missed detection
  kBlocked,      // the pipeline blocked a region it occupied: it had been seen
};
[[nodiscard]] const char* to_string(ObstacleSight sight) noexcept;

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
  // The obstacle hit (index into World::obstacles), -1 without a collision.
  int collided_obstacle = -1;
  // Filled by the flight's runner, not the judge: what the pipeline had
  // made of that obstacle, and whether the pipeline was holding or escaping
  // (no region free) when the flight ended.
  ObstacleSight collided_sight = ObstacleSight::kUnknown;
  bool held_at_end = false;

  [[nodiscard]] bool success() const noexcept { return reached && !collided; }
  [[nodiscard]] std::string end_reason() const;
};

class FlightJudge {
 public:
  FlightJudge(const world::World& world, double drone_radius_m, double goal_radius_m, double time_limit_s);

  // The vehicle is at p_world_m at simulated time t_s. Returns true once the
  // flight is over (goal reached, collision, time limit, divergence); later
  // calls change nothing. A collision also names the obstacle: the first one
  // the swept sphere touches along the segment since the last sample.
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

// Why a flight failed: exactly one cause per failed flight (docs/demo.md,
// "Failure causes"); kNone for a success. In order of precedence: an error
// of the run (what it flew is not a flight's result), divergence, a
// collision (seen or unseen by the pipeline; kCollision when there is no
// truth to tell), the time limit (holding when the pipeline was holding or
// escaping at the end, moving otherwise); a flight that ended with none of
// these (stopped early) is an error too.
enum class FailureCause : std::uint8_t {
  kNone,  // success
  kCollisionSeen,
  kCollisionUnseen,
  kCollision,
  kTimeoutHolding,
  kTimeoutMoving,
  kDiverged,
  kError,
};
inline constexpr FailureCause kFailureCauses[] = {
    FailureCause::kCollisionSeen, FailureCause::kCollisionUnseen, FailureCause::kCollision,
    FailureCause::kTimeoutHolding, FailureCause::kTimeoutMoving,  FailureCause::kDiverged,
    FailureCause::kError};
// "collision_seen", ..., "error"; "none" for kNone.
[[nodiscard]] const char* to_string(FailureCause cause) noexcept;
[[nodiscard]] FailureCause failure_cause(const FlightOutcome& outcome, bool run_error) noexcept;

// True for the flight modes (pipeline::to_string(FlightMode)) in which the
// vehicle is not flying a region for want of a free one: "holding" and
// "escaping" (the escape climb and the wait after it; docs/demo.md).
[[nodiscard]] bool holding_for_lack_of_free_region(std::string_view flight_mode) noexcept;

// The default time limit of a world: 3 x its straight-line time at
// cruise_speed_m_s, plus 20 s (take-off, detours, the approach).
[[nodiscard]] double default_time_limit_s(const world::World& world, double cruise_speed_m_s) noexcept;

}  // namespace tgboa::demo
