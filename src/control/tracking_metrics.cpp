#include "tgboa/control/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::control {

void TrackingMetrics::update(double t_s, double dt_s, const Eigen::Vector3d& p_m, const Eigen::Vector3d& euler_rad,
                             const TrackingReference& ref, bool saturated) noexcept {
  const double t_start_step = t_s - dt_s;
  if (ref.waypoint_index != current_index_ || !open_) {
    if (open_) close_current(t_start_step);
    current_ = Waypoint{};
    current_.index = ref.waypoint_index;
    current_.target_m = ref.target_m;
    // The first window starts from where the vehicle is; later ones from the
    // previous target, so that overshoot is measured along the commanded step.
    current_.from_m = have_last_target_ ? last_target_m_ : p_m;
    current_.step_m = (current_.target_m - current_.from_m).norm();
    current_.start_s = t_start_step;
    current_.last_outside_s = t_start_step - 1.0;
    current_index_ = ref.waypoint_index;
    open_ = true;
    last_target_m_ = ref.target_m;
    have_last_target_ = true;
  }

  const Eigen::Vector3d error = p_m - current_.target_m;
  const double error_m = error.norm();
  if (error_m >= tolerance_m_) {
    current_.last_outside_s = t_s;
    current_.max_error_after_settling_m = 0.0;
  } else {
    current_.max_error_after_settling_m = std::max(current_.max_error_after_settling_m, error_m);
  }
  if (current_.step_m > 0.0) {
    const Eigen::Vector3d direction = (current_.target_m - current_.from_m) / current_.step_m;
    current_.overshoot_m = std::max(current_.overshoot_m, error.dot(direction));
  }
  current_.steady_state_error_m = error_m;

  sum_sq_error_ += (p_m - ref.position_m).squaredNorm();
  ++samples_;
  // Angle between body z and world z: cos(tilt) = cos(phi) cos(theta).
  const double cos_tilt = std::clamp(std::cos(euler_rad.x()) * std::cos(euler_rad.y()), -1.0, 1.0);
  peak_tilt_rad_ = std::max(peak_tilt_rad_, std::acos(cos_tilt));
  if (saturated) {
    if (std::isnan(first_saturation_s_)) first_saturation_s_ = t_start_step;
    saturation_s_ += dt_s;
  }
}

void TrackingMetrics::close_current(double t_s) noexcept {
  current_.end_s = t_s;
  // Settled iff the last step of the window was inside the tolerance.
  if (current_.last_outside_s < t_s) {
    current_.settling_s = std::max(0.0, current_.last_outside_s - current_.start_s);
  }
  if (count_ < kMaxWaypoints) waypoints_[static_cast<std::size_t>(count_)] = current_;
  ++count_;
  open_ = false;
}

void TrackingMetrics::finish(double t_s) noexcept {
  if (open_) close_current(t_s);
}

double TrackingMetrics::rms_error_m() const noexcept {
  return samples_ > 0 ? std::sqrt(sum_sq_error_ / static_cast<double>(samples_)) : 0.0;
}

}  // namespace tgboa::control
