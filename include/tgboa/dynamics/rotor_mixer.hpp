#pragma once
// Maps the control inputs of (10) to rotor speeds and back.
//
//   u1 = F1 + F2 + F3 + F4                      total thrust [N]
//   u2 = F4 - F2                                roll:  tau_x = l u2  [N]
//   u3 = F1 - F3                                pitch: tau_y = l u3  [N]
//   u4 = c (-w1^2 + w2^2 - w3^2 + w4^2)         yaw torque [N m]
//
// with F_i = b w_i^2. This is (10) with the paper's u2/u3 swap resolved the way
// sections 2.4.3-2.4.4 use them (u2 rolls, u3 pitches), and c multiplying
// w_i^2 instead of F_i: Table 2's unit for c is per squared rotor speed, read
// as N m s^2/rad^2 (the printed N s^2 rad^-2 lacks the metre); see
// docs/paper-notes.md M6, M14.
// Rotor positions in the body frame (FLU): 1 at -x, 2 at -y, 3 at +x, 4 at +y;
// rotors 1 and 3 spin about +z, 2 and 4 about -z.

#include <Eigen/Core>

#include "tgboa/dynamics/vehicle_params.hpp"

namespace tgboa::dynamics {

class RotorMixer {
 public:
  struct Result {
    Eigen::Vector4d speeds_rad_s = Eigen::Vector4d::Zero();
    bool saturated = false;  // some rotor was asked for more (or less) than it gives
  };

  explicit RotorMixer(const VehicleParams& params) noexcept;

  // Rotor speeds that realise u, each clamped to [min, max]. A negative force
  // request maps to the minimum speed (rotors do not reverse) and counts as
  // saturation when it is below what the minimum speed gives.
  [[nodiscard]] Result speeds_for(const Eigen::Vector4d& u) const noexcept;

  // The inputs (u1..u4) that the given rotor speeds actually produce.
  [[nodiscard]] Eigen::Vector4d inputs_for(const Eigen::Vector4d& speeds_rad_s) const noexcept;

  // w1 - w2 + w3 - w4, the relative rotor speed of the gyroscopic term (11).
  [[nodiscard]] static double relative_speed_rad_s(const Eigen::Vector4d& speeds_rad_s) noexcept {
    return speeds_rad_s[0] - speeds_rad_s[1] + speeds_rad_s[2] - speeds_rad_s[3];
  }

  [[nodiscard]] double min_speed_rad_s() const noexcept { return min_speed_rad_s_; }
  [[nodiscard]] double max_speed_rad_s() const noexcept { return max_speed_rad_s_; }

 private:
  double b_;
  double c_over_b_;
  double min_speed_rad_s_;
  double max_speed_rad_s_;
};

}  // namespace tgboa::dynamics
