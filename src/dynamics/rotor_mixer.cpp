#include "tgboa/dynamics/rotor_mixer.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::dynamics {

RotorMixer::RotorMixer(const VehicleParams& params) noexcept
    : b_(params.thrust_coeff_n_s2),
      c_over_b_(params.drag_coeff_n_m_s2 / params.thrust_coeff_n_s2),
      min_speed_rad_s_(params.rotor_speed_min_rad_s),
      max_speed_rad_s_(params.rotor_speed_max_rad_s) {}

RotorMixer::Result RotorMixer::speeds_for(const Eigen::Vector4d& u) const noexcept {
  // Inverse of the map in the header. With c = 0 there is no yaw authority;
  // the yaw request is then ignored rather than divided by zero.
  const double yaw_force = c_over_b_ > 0.0 ? u[3] / c_over_b_ : 0.0;  // -F1 + F2 - F3 + F4
  Eigen::Vector4d force_n;
  force_n[0] = 0.25 * (u[0] - yaw_force) + 0.5 * u[2];
  force_n[1] = 0.25 * (u[0] + yaw_force) - 0.5 * u[1];
  force_n[2] = 0.25 * (u[0] - yaw_force) - 0.5 * u[2];
  force_n[3] = 0.25 * (u[0] + yaw_force) + 0.5 * u[1];

  const double min_force_n = b_ * min_speed_rad_s_ * min_speed_rad_s_;
  const double max_force_n = b_ * max_speed_rad_s_ * max_speed_rad_s_;
  // A request exactly at a limit (zero thrust with a zero minimum speed, say)
  // must not count as saturation because of rounding.
  const double slack_n = 1e-9 * max_force_n;

  Result out;
  for (int i = 0; i < 4; ++i) {
    out.saturated = out.saturated || force_n[i] < min_force_n - slack_n || force_n[i] > max_force_n + slack_n;
    const double wanted = force_n[i] > 0.0 ? std::sqrt(force_n[i] / b_) : 0.0;
    out.speeds_rad_s[i] = std::clamp(wanted, min_speed_rad_s_, max_speed_rad_s_);
  }
  return out;
}

Eigen::Vector4d RotorMixer::inputs_for(const Eigen::Vector4d& speeds_rad_s) const noexcept {
  const Eigen::Vector4d f = b_ * speeds_rad_s.array().square().matrix();
  return {f.sum(), f[3] - f[1], f[0] - f[2], c_over_b_ * (-f[0] + f[1] - f[2] + f[3])};
}

}  // namespace tgboa::dynamics
