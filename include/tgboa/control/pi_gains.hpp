#pragma once
// The two gains of one PI-like backstepping stage. Each stage of section 2.4
// imposes   e_dot = -k e - k0 Ie,  Ie_dot = e,   i.e. the closed loop
//
//   d/dt (Ie, e) = A (Ie, e),   A = [[0, 1], [-k0, -k]]        (21), (50)
//
// whose characteristic polynomial is s^2 + k s + k0. A is Hurwitz iff k > 0
// and k0 > 0; the profile picks k, k0 from two real poles -a, -b: k = a + b,
// k0 = a b (docs/controller.md).

#include <Eigen/Core>
#include <string>

#include "tgboa/core/params.hpp"

namespace tgboa::control {

struct PiGains {
  double k_per_s = 1.0;
  double k0_per_s2 = 0.1;

  template <class V>
  void visit(V& v) {
    v.real("k", k_per_s, {1e-6, 1e5}, "1/s", "Proportional gain k of the stage");
    v.real("k0", k0_per_s2, {1e-9, 1e7}, "1/s^2", "Integral gain k0 of the stage (on the integral of the error)");
  }

  // The closed-loop matrix of this stage, states (Ie, e).
  [[nodiscard]] Eigen::Matrix2d closed_loop_matrix() const noexcept {
    Eigen::Matrix2d a;
    a << 0.0, 1.0, -k0_per_s2, -k_per_s;
    return a;
  }

  // The real part of the slowest eigenvalue of A (negative when Hurwitz).
  [[nodiscard]] double slowest_real_part() const noexcept;

  // Throws core::ConfigError(key) unless A is Hurwitz.
  void validate(const std::string& key) const;
};

}  // namespace tgboa::control
