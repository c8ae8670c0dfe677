#pragma once
// How well a flight tracked its reference, accumulated online in fixed
// storage: per waypoint (settling time, overshoot, steady-state error) and
// over the whole flight (RMS error, peak tilt, time with saturated rotors).
//
// A waypoint's window runs from the step its index first appears in the
// reference until the next index appears (or finish()). Within it:
//  - settling time: from the window start to the first instant after which
//    |p - target| stays below the tolerance until the window ends; NaN when
//    the window ends outside the tolerance;
//  - overshoot: the largest excursion of p past the target along the
//    direction from the previous target (or the start point) to this one;
//  - steady-state error: |p - target| on the last step of the window.
//
// Single-threaded; update() is noexcept and allocation-free. Windows past
// kMaxWaypoints still count in the totals but are not itemised.

#include <Eigen/Core>
#include <array>
#include <limits>

#include "tgboa/control/tracking_reference.hpp"

namespace tgboa::control {

class TrackingMetrics {
 public:
  static constexpr int kMaxWaypoints = 256;

  struct Waypoint {
    int index = -1;
    Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d from_m = Eigen::Vector3d::Zero();
    double start_s = 0.0;
    double end_s = 0.0;
    double settling_s = std::numeric_limits<double>::quiet_NaN();
    double overshoot_m = 0.0;
    double step_m = 0.0;  // |target - from|
    double steady_state_error_m = 0.0;
    double max_error_after_settling_m = 0.0;
    // Online state.
    double last_outside_s = -1.0;  // end time of the last step outside the tolerance; < start: never
  };

  explicit TrackingMetrics(double tolerance_m) noexcept : tolerance_m_(tolerance_m) {}

  // One control step ending at t_s (state after the step), of length dt_s.
  void update(double t_s, double dt_s, const Eigen::Vector3d& p_m, const Eigen::Vector3d& euler_rad,
              const TrackingReference& ref, bool saturated) noexcept;
  // Closes the last window at t_s.
  void finish(double t_s) noexcept;

  [[nodiscard]] int waypoint_count() const noexcept { return count_ < kMaxWaypoints ? count_ : kMaxWaypoints; }
  [[nodiscard]] const Waypoint& waypoint(int i) const noexcept { return waypoints_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double rms_error_m() const noexcept;
  [[nodiscard]] double peak_tilt_rad() const noexcept { return peak_tilt_rad_; }
  [[nodiscard]] double saturation_s() const noexcept { return saturation_s_; }
  [[nodiscard]] double first_saturation_s() const noexcept { return first_saturation_s_; }
  [[nodiscard]] double tolerance_m() const noexcept { return tolerance_m_; }

 private:
  void close_current(double t_s) noexcept;

  double tolerance_m_;
  std::array<Waypoint, kMaxWaypoints> waypoints_{};
  int count_ = 0;  // windows opened, including ones past kMaxWaypoints
  int current_index_ = -1;
  bool open_ = false;
  Waypoint current_;
  Eigen::Vector3d last_target_m_ = Eigen::Vector3d::Zero();
  bool have_last_target_ = false;
  double sum_sq_error_ = 0.0;
  long long samples_ = 0;
  double peak_tilt_rad_ = 0.0;
  double saturation_s_ = 0.0;
  double first_saturation_s_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace tgboa::control
