#pragma once
// The Newton-Euler model of section 2.4.1, equation (12), integrated with RK4.
//
//   p_ddot     = R(Theta) e3 u1 / m - g e3 + F_ext / m      (full rotation (8))
//   J Omega_dot = -Omega x J Omega - Omega x (J_R w_R e3) + tau
//   Theta_dot  = Omega                  (small_angle, as (12))  or  W(Theta) Omega  (full, (9))
//
// with u1 and tau = (l u2, l u3, u4) produced by the rotor speeds (RotorMixer)
// and w_R = w1 - w2 + w3 - w4. In the small-angle form the body rates are the
// Euler-angle rates, which is exactly (12).
//
// A plain single-threaded class: construct at start-up, then step() from one
// thread (the control/physics thread). step() does no allocation and no I/O.

#include <Eigen/Core>

#include "tgboa/dynamics/rotor_mixer.hpp"
#include "tgboa/dynamics/state.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"

namespace tgboa::dynamics {

class QuadrotorModel {
 public:
  struct StepStatus {
    bool saturated = false;  // the mixer clamped at least one rotor this step
    bool finite = true;      // false: the step produced NaN/inf and was rejected
  };

  explicit QuadrotorModel(const VehicleParams& params) noexcept;

  // Puts the vehicle in the given state with the rotors at hover speed.
  void reset(const State& state) noexcept;

  // Constant force in the world frame on the centre of mass (wind, a tether):
  // the disturbance the controller's integral terms must reject.
  void set_external_force(const Eigen::Vector3d& f_world_n) noexcept { external_force_n_ = f_world_n; }

  // Advances by dt_s with the inputs held, in `substeps` equal RK4 steps.
  // The inputs u = (u1 [N], u2 [N], u3 [N], u4 [N m]) go through the mixer
  // (saturation) and, if configured, the first-order motor lag, which is
  // discretised exactly over dt_s and then held. If the new state is not
  // finite it is rejected: the last finite state is kept, the model latches
  // diverged() and every later step returns finite = false.
  StepStatus step(const Eigen::Vector4d& u_command, double dt_s, int substeps = 1) noexcept;

  // dx/dt for the given state and rotor speeds (held constant).
  [[nodiscard]] StateVector derivative(const StateVector& x, const Eigen::Vector4d& speeds_rad_s) const noexcept;

  [[nodiscard]] const State& state() const noexcept { return state_; }
  [[nodiscard]] const Eigen::Vector4d& rotor_speeds_rad_s() const noexcept { return rotor_speeds_rad_s_; }
  // What the rotors delivered during the last step (after saturation and lag).
  [[nodiscard]] const Eigen::Vector4d& applied_inputs() const noexcept { return applied_inputs_; }
  [[nodiscard]] double relative_rotor_speed_rad_s() const noexcept {
    return RotorMixer::relative_speed_rad_s(rotor_speeds_rad_s_);
  }
  [[nodiscard]] bool diverged() const noexcept { return diverged_; }
  [[nodiscard]] const VehicleParams& params() const noexcept { return params_; }
  [[nodiscard]] const RotorMixer& mixer() const noexcept { return mixer_; }

 private:
  VehicleParams params_;
  RotorMixer mixer_;
  State state_;
  Eigen::Vector4d rotor_speeds_rad_s_ = Eigen::Vector4d::Zero();
  Eigen::Vector4d applied_inputs_ = Eigen::Vector4d::Zero();
  Eigen::Vector3d external_force_n_ = Eigen::Vector3d::Zero();
  bool diverged_ = false;
};

}  // namespace tgboa::dynamics
