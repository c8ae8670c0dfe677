// The flight metrics on hand-made signals.

#include "tgboa/control/tracking_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tgboa::control {
namespace {

TrackingReference at(const Eigen::Vector3d& target, int index) {
  TrackingReference r;
  r.position_m = target;
  r.target_m = target;
  r.waypoint_index = index;
  return r;
}

TEST(TrackingMetrics, SettlingIsWhenTheErrorLastLeftTheBand) {
  TrackingMetrics m(0.05);
  const double dt = 0.1;
  const Eigen::Vector3d target(1.0, 0.0, 0.0);
  // x: 0, 0.5, 0.9, 1.1 (overshoot 10 cm), 1.02, 1.0 ... held.
  const double xs[] = {0.5, 0.9, 1.1, 1.02, 1.0, 1.0, 1.0};
  double t = 0.0;
  for (double x : xs) {
    t += dt;
    m.update(t, dt, Eigen::Vector3d(x, 0.0, 0.0), Eigen::Vector3d::Zero(), at(target, 0), false);
  }
  m.finish(t);
  ASSERT_EQ(m.waypoint_count(), 1);
  const auto& w = m.waypoint(0);
  EXPECT_NEAR(w.settling_s, 0.3, 1e-12);  // the step ending at 0.3 s was the last outside
  EXPECT_NEAR(w.overshoot_m, 0.1, 1e-12);
  EXPECT_NEAR(w.steady_state_error_m, 0.0, 1e-12);
}

TEST(TrackingMetrics, UnsettledWindowReportsNaNAndSaturationIsTimed) {
  TrackingMetrics m(0.05);
  m.update(0.1, 0.1, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.0, 0.0), at(Eigen::Vector3d(1, 0, 0), 0), true);
  m.update(0.2, 0.1, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero(), at(Eigen::Vector3d(2, 0, 0), 1), false);
  m.finish(0.2);
  ASSERT_EQ(m.waypoint_count(), 2);
  EXPECT_TRUE(std::isnan(m.waypoint(0).settling_s));
  EXPECT_TRUE(std::isnan(m.waypoint(1).settling_s));
  EXPECT_NEAR(m.waypoint(1).step_m, 1.0, 1e-12);  // measured from the previous target
  EXPECT_NEAR(m.saturation_s(), 0.1, 1e-12);
  EXPECT_NEAR(m.peak_tilt_rad(), 0.1, 1e-12);
  EXPECT_NEAR(m.rms_error_m(), 1.0, 1e-12);  // 1 m behind the reference on both steps
}

}  // namespace
}  // namespace tgboa::control
