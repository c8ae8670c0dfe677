#pragma once
// One classical Runge-Kutta step for a fixed-size Eigen state. The
// derivative is a callable f(x) -> dx/dt; inputs are held over the step
// (zero-order hold), as a digital controller applies them.

namespace tgboa::dynamics {

template <class Vector, class Derivative>
[[nodiscard]] Vector rk4_step(const Vector& x, double h_s, const Derivative& f) noexcept {
  const Vector k1 = f(x);
  const Vector k2 = f(Vector(x + (0.5 * h_s) * k1));
  const Vector k3 = f(Vector(x + (0.5 * h_s) * k2));
  const Vector k4 = f(Vector(x + h_s * k3));
  return x + (h_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace tgboa::dynamics
