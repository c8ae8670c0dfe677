#include "tgboa/control/controller_params.hpp"

namespace tgboa::control {

void ControllerParams::validate() const {
  z1.validate("control.z1");
  z2.validate("control.z2");
  x1.validate("control.x1");
  x2.validate("control.x2");
  theta1.validate("control.theta1");
  theta2.validate("control.theta2");
  y1.validate("control.y1");
  y2.validate("control.y2");
  phi1.validate("control.phi1");
  phi2.validate("control.phi2");
  psi1.validate("control.psi1");
  psi2.validate("control.psi2");
  if (!(min_thrust_ratio < max_thrust_ratio)) {
    throw core::ConfigError("control.min_thrust_ratio", "must be below control.max_thrust_ratio");
  }
}

}  // namespace tgboa::control
