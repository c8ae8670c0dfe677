// The profile's gains make every closed-loop matrix of section 2.4 Hurwitz.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <string>
#include <utility>
#include <vector>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/core/config_error.hpp"

namespace tgboa::control {
namespace {

std::vector<std::pair<std::string, PiGains>> all_stages(const ControllerParams& p) {
  return {{"z1", p.z1},         {"z2", p.z2},         {"x1", p.x1},     {"x2", p.x2},
          {"theta1", p.theta1}, {"theta2", p.theta2}, {"y1", p.y1},     {"y2", p.y2},
          {"phi1", p.phi1},     {"phi2", p.phi2},     {"psi1", p.psi1}, {"psi2", p.psi2}};
}

TEST(ControllerGains, EveryClosedLoopMatrixIsHurwitzWithTheDefaultProfile) {
  const ControllerParams params;
  for (const auto& [name, gains] : all_stages(params)) {
    const Eigen::Matrix2d a = gains.closed_loop_matrix();
    // The structure of (21) and (50).
    EXPECT_EQ(a(0, 0), 0.0);
    EXPECT_EQ(a(0, 1), 1.0);
    const Eigen::EigenSolver<Eigen::Matrix2d> solver(a);
    for (int i = 0; i < 2; ++i) {
      const auto lambda = solver.eigenvalues()[i];
      EXPECT_LT(lambda.real(), 0.0) << name << " eigenvalue " << lambda;
      std::cout << "A_" << name << ": lambda" << i + 1 << " = " << lambda.real()
                << (lambda.imag() != 0.0 ? " +/- i" + std::to_string(std::abs(lambda.imag())) : std::string()) << "\n";
    }
  }
  EXPECT_NO_THROW(params.validate());
}

TEST(ControllerGains, InnerStagesAreFasterThanTheStagesTheyServe) {
  // Time-scale separation the cascade relies on (the derivatives of the
  // virtual controls are estimated, not exact): the fast pole of each inner
  // attitude, rate and yaw-rate stage is at least three times the one
  // outside it, each velocity stage at least 1.5 times its position stage.
  const ControllerParams p;
  const auto fast_pole = [](const PiGains& g) {
    const Eigen::EigenSolver<Eigen::Matrix2d> s(g.closed_loop_matrix());
    return std::min(s.eigenvalues()[0].real(), s.eigenvalues()[1].real());
  };
  EXPECT_GE(fast_pole(p.x2) / fast_pole(p.x1), 1.5);
  EXPECT_GE(fast_pole(p.y2) / fast_pole(p.y1), 1.5);
  EXPECT_GE(fast_pole(p.theta1) / fast_pole(p.x2), 3.0);
  EXPECT_GE(fast_pole(p.theta2) / fast_pole(p.theta1), 3.0);
  EXPECT_GE(fast_pole(p.phi1) / fast_pole(p.y2), 3.0);
  EXPECT_GE(fast_pole(p.phi2) / fast_pole(p.phi1), 3.0);
  EXPECT_GE(fast_pole(p.z2) / fast_pole(p.z1), 1.5);
  EXPECT_GE(fast_pole(p.psi2) / fast_pole(p.psi1), 3.0);
}

TEST(ControllerGains, ValidateNamesTheStageWhenAGainBreaksStability) {
  ControllerParams p;
  p.theta2.k0_per_s2 = -1.0;
  try {
    p.validate();
    FAIL() << "expected ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "control.theta2");
  }
}

}  // namespace
}  // namespace tgboa::control
