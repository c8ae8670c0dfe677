#pragma once
// The 12 states of the paper's model (12): position and velocity in the world
// frame (FLU, z up), Euler angles (roll phi, pitch theta, yaw psi; ZYX order
// as in (8)) and body rates (p, q, r). One contiguous vector so the
// integrator can treat it as a point in R^12.

#include <Eigen/Core>

namespace tgboa::dynamics {

using StateVector = Eigen::Matrix<double, 12, 1>;

struct State {
  // Offsets of the four 3-vectors inside the state vector.
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 3;
  static constexpr int kEuler = 6;
  static constexpr int kRates = 9;

  StateVector vec = StateVector::Zero();

  [[nodiscard]] static State at_rest(const Eigen::Vector3d& p_world_m) noexcept {
    State s;
    s.vec.segment<3>(kPosition) = p_world_m;
    return s;
  }

  [[nodiscard]] Eigen::Vector3d position_m() const noexcept { return vec.segment<3>(kPosition); }
  [[nodiscard]] Eigen::Vector3d velocity_m_s() const noexcept { return vec.segment<3>(kVelocity); }
  [[nodiscard]] Eigen::Vector3d euler_rad() const noexcept { return vec.segment<3>(kEuler); }
  [[nodiscard]] Eigen::Vector3d rates_rad_s() const noexcept { return vec.segment<3>(kRates); }

  [[nodiscard]] double roll_rad() const noexcept { return vec[kEuler + 0]; }
  [[nodiscard]] double pitch_rad() const noexcept { return vec[kEuler + 1]; }
  [[nodiscard]] double yaw_rad() const noexcept { return vec[kEuler + 2]; }
};

}  // namespace tgboa::dynamics
