#include "tgboa/control/backstepping_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tgboa::control {
namespace {

// Divides by a cosine (or a thrust) without ever dividing by something near
// zero: the magnitude is floored, the sign kept.
[[nodiscard]] double safe_divisor(double value, double floor) noexcept {
  if (std::abs(value) >= floor) return value;
  return value < 0.0 ? -floor : floor;
}

[[nodiscard]] double wrap_pi(double angle_rad) noexcept {
  return std::remainder(angle_rad, 2.0 * std::numbers::pi);
}

[[nodiscard]] double clamp_abs(double value, double limit, bool& limited) noexcept {
  if (value > limit) {
    limited = true;
    return limit;
  }
  if (value < -limit) {
    limited = true;
    return -limit;
  }
  return value;
}

}  // namespace

BacksteppingController::BacksteppingController(const dynamics::VehicleParams& vehicle, const ControllerParams& params,
                                               double step_s) noexcept
    : vehicle_(vehicle),
      params_(params),
      step_s_(step_s),
      sin_max_tilt_(std::sin(params.max_tilt_rad)),
      d_sin_theta_d_(params.derivative_filter_s, step_s),
      d_theta_2d_(params.derivative_filter_s, step_s),
      d_sin_phi_d_(params.derivative_filter_s, step_s),
      d_phi_2d_(params.derivative_filter_s, step_s) {}

void BacksteppingController::reset() noexcept {
  i_ = Integrators{};
  d_sin_theta_d_.reset();
  d_theta_2d_.reset();
  d_sin_phi_d_.reset();
  d_phi_2d_.reset();
}

BacksteppingController::Output BacksteppingController::compute(const dynamics::State& state,
                                                               const TrackingReference& ref,
                                                               double relative_rotor_speed_rad_s,
                                                               bool actuators_saturated) noexcept {
  const ControllerParams& k = params_;
  const double m = vehicle_.mass_kg;
  const double g = vehicle_.gravity_m_s2;
  const double jx = vehicle_.jx_kg_m2;
  const double jy = vehicle_.jy_kg_m2;
  const double jz = vehicle_.jz_kg_m2;
  const double jr = vehicle_.jr_kg_m2;
  const double l = vehicle_.arm_length_m;
  const double w_r = relative_rotor_speed_rad_s;
  const double dt = step_s_;

  const Eigen::Vector3d p = state.position_m();
  const Eigen::Vector3d v = state.velocity_m_s();
  const double phi = state.roll_rad();
  const double theta = state.pitch_rad();
  const double psi = state.yaw_rad();
  // phi_2, theta_2, psi_2 of (13): under the paper's small-angle kinematics
  // the Euler rates are the body rates.
  const Eigen::Vector3d rates = state.rates_rad_s();
  const double phi_2 = rates[0];
  const double theta_2 = rates[1];
  const double psi_2 = rates[2];
  const double c_phi = std::cos(phi);
  const double s_phi = std::sin(phi);
  const double c_theta = std::cos(theta);
  const double s_theta = std::sin(theta);
  const double c_psi = std::cos(psi);
  const double s_psi = std::sin(psi);

  Output out;

  // ---- Altitude, (16)-(20).
  const double e_z1 = p.z() - ref.position_m.z();
  bool z_speed_limited = false;
  const double z_2d = clamp_abs(ref.velocity_m_s.z() - k.z1.k_per_s * e_z1 - k.z1.k0_per_s2 * i_.z1,
                                k.max_vertical_speed_m_s, z_speed_limited);
  // (18). While the speed limit holds z_2d, its gain terms are dropped (they
  // differentiate what the clamp cut off) and only the reference's
  // acceleration is fed forward: 0 for step references, the derivative of
  // the constant clamped value (docs/paper-notes.md C15).
  const double z_2d_dot = z_speed_limited ? ref.acceleration_m_s2.z()
                                          : ref.acceleration_m_s2.z() -
                                                k.z1.k_per_s * (v.z() - ref.velocity_m_s.z()) -
                                                k.z1.k0_per_s2 * e_z1;
  const double e_z2 = v.z() - z_2d;
  const double u1_raw = m * (z_2d_dot + g - k.z2.k_per_s * e_z2 - k.z2.k0_per_s2 * i_.z2) /
                        std::max(c_phi * c_theta, k.min_cosine);
  const double u1_min = k.min_thrust_ratio * m * g;
  const double u1_max = k.max_thrust_ratio * m * g;
  const double u1 = std::clamp(u1_raw, u1_min, u1_max);
  const bool thrust_limited = u1 != u1_raw;

  // ---- Horizontal position and velocity, (23)-(27) and (34)-(38).
  const double e_x1 = p.x() - ref.position_m.x();
  const double e_y1 = p.y() - ref.position_m.y();
  double x_2d = ref.velocity_m_s.x() - k.x1.k_per_s * e_x1 - k.x1.k0_per_s2 * i_.x1;
  double y_2d = ref.velocity_m_s.y() - k.y1.k_per_s * e_y1 - k.y1.k0_per_s2 * i_.y1;
  double x_2d_dot = ref.acceleration_m_s2.x() - k.x1.k_per_s * (v.x() - ref.velocity_m_s.x()) - k.x1.k0_per_s2 * e_x1;
  double y_2d_dot = ref.acceleration_m_s2.y() - k.y1.k_per_s * (v.y() - ref.velocity_m_s.y()) - k.y1.k0_per_s2 * e_y1;
  const double speed_d = std::hypot(x_2d, y_2d);
  const bool xy_speed_limited = speed_d > k.max_horizontal_speed_m_s;
  // (25), (36), and while the speed limit holds (x_2d, y_2d) only the
  // reference's acceleration is fed forward, as for z (paper-notes C15).
  if (xy_speed_limited) {
    const double scale = k.max_horizontal_speed_m_s / speed_d;
    x_2d *= scale;
    y_2d *= scale;
    x_2d_dot = ref.acceleration_m_s2.x();
    y_2d_dot = ref.acceleration_m_s2.y();
  }
  const double e_x2 = v.x() - x_2d;
  const double e_y2 = v.y() - y_2d;
  // Desired accelerations; (27) and (38) solve the translational equations
  // of (14) for sin(theta_d) and sin(phi_d) with the u1 just computed.
  const double ax_d = x_2d_dot - k.x2.k_per_s * e_x2 - k.x2.k0_per_s2 * i_.x2;
  const double ay_d = y_2d_dot - k.y2.k_per_s * e_y2 - k.y2.k0_per_s2 * i_.y2;
  bool theta_tilt_limited = false;
  bool phi_tilt_limited = false;
  const double s_theta_d = clamp_abs((m * ax_d - s_phi * s_psi * u1) / (safe_divisor(c_phi * c_psi, k.min_cosine) * u1),
                                     sin_max_tilt_, theta_tilt_limited);
  const double s_phi_d = clamp_abs((c_phi * s_theta * s_psi * u1 - m * ay_d) / (safe_divisor(c_psi, k.min_cosine) * u1),
                                   sin_max_tilt_, phi_tilt_limited);

  // ---- Pitch, (28)-(32): u3.
  const double s_theta_d_dot = d_sin_theta_d_.update(s_theta_d);
  const double e_theta1 = s_theta - s_theta_d;
  bool theta_rate_limited = false;
  const double theta_2d = clamp_abs(
      (s_theta_d_dot - k.theta1.k_per_s * e_theta1 - k.theta1.k0_per_s2 * i_.theta1) / std::max(c_theta, k.min_cosine),
      k.max_angular_rate_rad_s, theta_rate_limited);
  const double theta_2d_dot = d_theta_2d_.update(theta_2d);
  const double e_theta2 = theta_2 - theta_2d;
  const double u3 = (jy / l) * (theta_2d_dot - k.theta2.k_per_s * e_theta2 - k.theta2.k0_per_s2 * i_.theta2 -
                                ((jz - jx) / jy) * phi_2 * psi_2 - (jr / jy) * phi_2 * w_r);

  // ---- Roll, (39)-(43): u2.
  const double s_phi_d_dot = d_sin_phi_d_.update(s_phi_d);
  const double e_phi1 = s_phi - s_phi_d;
  bool phi_rate_limited = false;
  const double phi_2d = clamp_abs(
      (s_phi_d_dot - k.phi1.k_per_s * e_phi1 - k.phi1.k0_per_s2 * i_.phi1) / std::max(c_phi, k.min_cosine),
      k.max_angular_rate_rad_s, phi_rate_limited);
  const double phi_2d_dot = d_phi_2d_.update(phi_2d);
  const double e_phi2 = phi_2 - phi_2d;
  const double u2 = (jx / l) * (phi_2d_dot - k.phi2.k_per_s * e_phi2 - k.phi2.k0_per_s2 * i_.phi2 -
                                ((jy - jz) / jx) * theta_2 * psi_2 + (jr / jx) * theta_2 * w_r);

  // ---- Yaw, (45)-(49): u4.
  const double e_psi1 = wrap_pi(psi - ref.yaw_rad);
  const double psi_2d = ref.yaw_rate_rad_s - k.psi1.k_per_s * e_psi1 - k.psi1.k0_per_s2 * i_.psi1;
  const double psi_2d_dot =
      ref.yaw_accel_rad_s2 - k.psi1.k_per_s * (psi_2 - ref.yaw_rate_rad_s) - k.psi1.k0_per_s2 * e_psi1;
  const double e_psi2 = psi_2 - psi_2d;
  const double u4 =
      jz * (psi_2d_dot - k.psi2.k_per_s * e_psi2 - k.psi2.k0_per_s2 * i_.psi2 - ((jx - jy) / jz) * phi_2 * theta_2);

  // ---- Integrators (Ie_dot = e), frozen while their stage's output is clamped.
  // Position and velocity integrators integrate the error clipped to a band
  // around zero: a large step (the paper's 2 m jumps) charges them only a
  // little, while any persistent error, however large, still drives them
  // (Ie_dot = 0 only at e = 0), so integral action is kept.
  const double band_p = k.integral_band_m;
  const double band_v = k.integral_band_m_s;
  if (!z_speed_limited) i_.z1 += std::clamp(e_z1, -band_p, band_p) * dt;
  if (!thrust_limited && !actuators_saturated) i_.z2 += std::clamp(e_z2, -band_v, band_v) * dt;
  if (!xy_speed_limited) {
    i_.x1 += std::clamp(e_x1, -band_p, band_p) * dt;
    i_.y1 += std::clamp(e_y1, -band_p, band_p) * dt;
  }
  if (!theta_tilt_limited) i_.x2 += std::clamp(e_x2, -band_v, band_v) * dt;
  if (!phi_tilt_limited) i_.y2 += std::clamp(e_y2, -band_v, band_v) * dt;
  if (!theta_rate_limited) i_.theta1 += e_theta1 * dt;
  if (!phi_rate_limited) i_.phi1 += e_phi1 * dt;
  if (!actuators_saturated) {
    i_.theta2 += e_theta2 * dt;
    i_.phi2 += e_phi2 * dt;
    i_.psi2 += e_psi2 * dt;
  }
  i_.psi1 += e_psi1 * dt;

  out.u = Eigen::Vector4d(u1, u2, u3, u4);
  out.roll_d_rad = std::asin(s_phi_d);
  out.pitch_d_rad = std::asin(s_theta_d);
  out.speed_limited = z_speed_limited || xy_speed_limited;
  out.tilt_limited = theta_tilt_limited || phi_tilt_limited;
  out.rate_limited = theta_rate_limited || phi_rate_limited;
  out.thrust_limited = thrust_limited;
  return out;
}

}  // namespace tgboa::control
