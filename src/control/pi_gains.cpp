#include "tgboa/control/pi_gains.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>


namespace tgboa::control {

double PiGains::slowest_real_part() const noexcept {
  const Eigen::Matrix2d a = closed_loop_matrix();
  const Eigen::EigenSolver<Eigen::Matrix2d> solver(a, /*computeEigenvectors=*/false);
  const auto eig = solver.eigenvalues();
  return std::max(eig[0].real(), eig[1].real());
}

void PiGains::validate(const std::string& key) const {
  // k > 0 and k0 > 0 is necessary and sufficient for s^2 + k s + k0; the
  // eigenvalue check says the same thing in the paper's terms.
  if (!(k_per_s > 0.0) || !(k0_per_s2 > 0.0) || !(slowest_real_part() < 0.0)) {
    throw core::ConfigError(key, fmt::format("gains k = {}, k0 = {} do not make A = [[0, 1], [-k0, -k]] Hurwitz",
                                             core::format_number(k_per_s), core::format_number(k0_per_s2)));
  }
}

}  // namespace tgboa::control
