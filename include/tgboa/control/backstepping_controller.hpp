#pragma once
// The cascaded PI-like backstepping controller of section 2.4: four
// subsystems of (14), each a chain of PI-like stages with virtual controls.
//
//   altitude      z -> z_2d -> u1                         (15)-(20)
//   longitudinal  x -> x_2d -> sin(theta_d) -> theta_2d -> u3   (22)-(32)
//   lateral       y -> y_2d -> sin(phi_d)   -> phi_2d   -> u2   (33)-(43)
//   yaw           psi -> psi_2d -> u4                     (44)-(49)
//
// Every stage imposes e_dot = -k e - k0 Ie (see PiGains). The controller
// uses its own VehicleParams (what it believes about the vehicle), which
// may differ from the simulated one. Limits the paper does not have, each
// with a reason in docs/controller.md: commanded speed, tilt, tilt rate and
// thrust are clamped, every cosine and u1 divided by is kept away from zero
// (min_cosine, min_thrust_ratio), and an integrator is frozen while the
// output of its stage is clamped (conditional integration against windup).
//
// A plain single-threaded class: construct at start-up (no allocation after
// that), then call compute() once per control period from the control thread.

#include <Eigen/Core>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/control/filtered_derivative.hpp"
#include "tgboa/control/tracking_reference.hpp"
#include "tgboa/dynamics/state.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"

namespace tgboa::control {

class BacksteppingController {
 public:
  struct Output {
    Eigen::Vector4d u = Eigen::Vector4d::Zero();  // u1 [N], u2 [N] (roll), u3 [N] (pitch), u4 [N m]
    double roll_d_rad = 0.0;                      // asin of the (clamped) sin(phi_d)
    double pitch_d_rad = 0.0;                     // asin of the (clamped) sin(theta_d)
    bool speed_limited = false;
    bool tilt_limited = false;
    bool rate_limited = false;
    bool thrust_limited = false;
  };

  // step_s is the control period: integrators and filtered derivatives assume
  // compute() is called exactly once per step_s.
  BacksteppingController(const dynamics::VehicleParams& vehicle, const ControllerParams& params, double step_s) noexcept;

  // Clears integrators and derivative filters (before a new flight).
  void reset() noexcept;

  // One control step. relative_rotor_speed_rad_s is w1 - w2 + w3 - w4 of the
  // last applied rotor speeds (the gyroscopic terms of (32), (43));
  // actuators_saturated says the mixer clamped a rotor on the last step, which
  // freezes the innermost integrators.
  [[nodiscard]] Output compute(const dynamics::State& state, const TrackingReference& ref,
                               double relative_rotor_speed_rad_s, bool actuators_saturated) noexcept;

  [[nodiscard]] const ControllerParams& params() const noexcept { return params_; }

 private:
  struct Integrators {
    double z1 = 0, z2 = 0, x1 = 0, x2 = 0, theta1 = 0, theta2 = 0;
    double y1 = 0, y2 = 0, phi1 = 0, phi2 = 0, psi1 = 0, psi2 = 0;
  };

  dynamics::VehicleParams vehicle_;
  ControllerParams params_;
  double step_s_;
  double sin_max_tilt_;
  Integrators i_;
  FilteredDerivative d_sin_theta_d_;
  FilteredDerivative d_theta_2d_;
  FilteredDerivative d_sin_phi_d_;
  FilteredDerivative d_phi_2d_;
};

}  // namespace tgboa::control
