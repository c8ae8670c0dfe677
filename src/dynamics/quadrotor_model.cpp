#include "tgboa/dynamics/quadrotor_model.hpp"

#include <cmath>

#include "tgboa/dynamics/rk4.hpp"

namespace tgboa::dynamics {

QuadrotorModel::QuadrotorModel(const VehicleParams& params) noexcept : params_(params), mixer_(params) {
  reset(State{});
}

void QuadrotorModel::reset(const State& state) noexcept {
  state_ = state;
  rotor_speeds_rad_s_.setConstant(params_.hover_rotor_speed_rad_s());
  applied_inputs_ = mixer_.inputs_for(rotor_speeds_rad_s_);
  diverged_ = false;
}

StateVector QuadrotorModel::derivative(const StateVector& x, const Eigen::Vector4d& speeds_rad_s) const noexcept {
  const VehicleParams& p = params_;
  const Eigen::Vector4d u = mixer_.inputs_for(speeds_rad_s);
  const double w_r = RotorMixer::relative_speed_rad_s(speeds_rad_s);

  const double phi = x[State::kEuler + 0];
  const double theta = x[State::kEuler + 1];
  const double psi = x[State::kEuler + 2];
  const double rate_p = x[State::kRates + 0];
  const double rate_q = x[State::kRates + 1];
  const double rate_r = x[State::kRates + 2];
  const double c_phi = std::cos(phi);
  const double s_phi = std::sin(phi);
  const double c_theta = std::cos(theta);
  const double s_theta = std::sin(theta);
  const double c_psi = std::cos(psi);
  const double s_psi = std::sin(psi);

  StateVector dx;
  dx.segment<3>(State::kPosition) = x.segment<3>(State::kVelocity);

  // Third column of R_DE (8): the thrust direction in the world frame.
  const double thrust_over_m = u[0] / p.mass_kg;
  dx[State::kVelocity + 0] = (c_phi * s_theta * c_psi + s_phi * s_psi) * thrust_over_m + external_force_n_.x() / p.mass_kg;
  dx[State::kVelocity + 1] = (c_phi * s_theta * s_psi - s_phi * c_psi) * thrust_over_m + external_force_n_.y() / p.mass_kg;
  dx[State::kVelocity + 2] = -p.gravity_m_s2 + c_phi * c_theta * thrust_over_m + external_force_n_.z() / p.mass_kg;

  if (p.attitude_kinematics == AttitudeKinematics::kSmallAngle) {
    dx.segment<3>(State::kEuler) = x.segment<3>(State::kRates);
  } else {
    // (9). cos(theta) = 0 is gimbal lock; the controller's tilt limit keeps
    // the vehicle far from it, and a blow-up is caught as a non-finite state.
    const double t_theta = s_theta / c_theta;
    dx[State::kEuler + 0] = rate_p + s_phi * t_theta * rate_q + c_phi * t_theta * rate_r;
    dx[State::kEuler + 1] = c_phi * rate_q - s_phi * rate_r;
    dx[State::kEuler + 2] = (s_phi * rate_q + c_phi * rate_r) / c_theta;
  }

  // Euler's equations with the gyroscopic torque of the rotors, as in (12).
  const double l = p.arm_length_m;
  dx[State::kRates + 0] = ((p.jy_kg_m2 - p.jz_kg_m2) * rate_q * rate_r - p.jr_kg_m2 * rate_q * w_r + l * u[1]) / p.jx_kg_m2;
  dx[State::kRates + 1] = ((p.jz_kg_m2 - p.jx_kg_m2) * rate_p * rate_r + p.jr_kg_m2 * rate_p * w_r + l * u[2]) / p.jy_kg_m2;
  dx[State::kRates + 2] = ((p.jx_kg_m2 - p.jy_kg_m2) * rate_p * rate_q + u[3]) / p.jz_kg_m2;
  return dx;
}

QuadrotorModel::StepStatus QuadrotorModel::step(const Eigen::Vector4d& u_command, double dt_s, int substeps) noexcept {
  StepStatus status;
  if (diverged_ || !u_command.allFinite() || !(dt_s > 0.0) || substeps < 1) {
    diverged_ = true;
    status.finite = false;
    return status;
  }
  const RotorMixer::Result mixed = mixer_.speeds_for(u_command);
  status.saturated = mixed.saturated;
  if (params_.motor_time_constant_s > 0.0) {
    const double alpha = 1.0 - std::exp(-dt_s / params_.motor_time_constant_s);
    rotor_speeds_rad_s_ += alpha * (mixed.speeds_rad_s - rotor_speeds_rad_s_);
  } else {
    rotor_speeds_rad_s_ = mixed.speeds_rad_s;
  }
  applied_inputs_ = mixer_.inputs_for(rotor_speeds_rad_s_);

  const double h_s = dt_s / substeps;
  const Eigen::Vector4d speeds = rotor_speeds_rad_s_;
  const auto f = [this, &speeds](const StateVector& x) noexcept { return derivative(x, speeds); };
  StateVector x = state_.vec;
  for (int i = 0; i < substeps; ++i) x = rk4_step(x, h_s, f);

  if (!x.allFinite()) {
    diverged_ = true;
    status.finite = false;
    return status;
  }
  state_.vec = x;
  return status;
}

}  // namespace tgboa::dynamics
