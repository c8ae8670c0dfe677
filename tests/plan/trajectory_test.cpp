#include <gtest/gtest.h>

#include "tgboa/plan/camera_model.hpp"
#include "tgboa/plan/equations.hpp"
#include "tgboa/plan/line_trajectory.hpp"

namespace tgboa::plan {
namespace {

TEST(LineTrajectory, DiscretisesIntoEqualStepsEndingAtTheTarget) {
  const auto t = make_line_trajectory(7, {1, 2, 3}, {10, 2.4, 0.613}, 5, 5.0);
  ASSERT_EQ(t.waypoint_count, 5);
  EXPECT_NEAR((t.waypoints_m[0] - Eigen::Vector3d(3, 2.48, 3.1226)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((t.waypoints_m[4] - Eigen::Vector3d(11, 4.4, 3.613)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.duration_s(), 25.0);
  EXPECT_NEAR((t.at(0.5) - Eigen::Vector3d(6, 3.2, 3.3065)).norm(), 0.0, 1e-12);
}

TEST(Equations, PrintTheTableFormsWithThreeDecimals) {
  const auto t = make_line_trajectory(7, Eigen::Vector3d::Zero(), {10, 2.4, 60.0 * 10 / 979.59}, 5, 5.0);
  EXPECT_EQ(vector_equation(t), "f7 = (0, 0, 0) + t(10, 2.4, 0.613)");
  EXPECT_EQ(parametric_equations(t), "x = 10t, y = 2.4t, z = 0.613t");
  EXPECT_EQ(symmetric_equations(t), "x/10 = y/2.4 = z/0.613");
}

TEST(Equations, ZeroComponentsLeaveTheRatioChain) {
  // R1: the paper's "x/10 = y/0 = z/0" divides by zero.
  const auto r1 = make_line_trajectory(1, Eigen::Vector3d::Zero(), {10, 0, 0}, 5, 5.0);
  EXPECT_EQ(symmetric_equations(r1), "y = 0, z = 0 (x free)");
  EXPECT_EQ(parametric_equations(r1), "x = 10t, y = 0, z = 0");
  const auto one_zero = make_line_trajectory(4, Eigen::Vector3d::Zero(), {10, 0, -1.838}, 5, 5.0);
  EXPECT_EQ(symmetric_equations(one_zero), "x/10 = z/-1.838, y = 0");
}

TEST(Equations, ShowANonZeroOrigin) {
  const auto t = make_line_trajectory(2, {1.5, -2, 0}, {10, -2.4, 0.613}, 5, 5.0);
  EXPECT_EQ(vector_equation(t), "f2 = (1.5, -2, 0) + t(10, -2.4, 0.613)");
  EXPECT_EQ(parametric_equations(t), "x = 1.5 + 10t, y = -2 - 2.4t, z = 0.613t");
  EXPECT_EQ(symmetric_equations(t), "(x - 1.5)/10 = (y + 2)/-2.4 = z/0.613");
}

TEST(CameraModel, ReproducesR7AndInvertsItself) {
  const CameraModel cam(CameraParams{}, 640, 480);
  const Eigen::Vector3d p = cam.target_point(80, 180, 10.0);
  EXPECT_NEAR(p.y(), 2.4, 1e-12);
  EXPECT_NEAR(p.z(), 0.6125, 1e-4);
  const Eigen::Vector2d uv = cam.project(p);
  EXPECT_NEAR(uv.x(), 80.0, 1e-9);
  EXPECT_NEAR(uv.y(), 180.0, 1e-9);
  CameraParams off;
  off.cx_px = 300;
  EXPECT_DOUBLE_EQ(CameraModel(off, 640, 480).cx_px(), 300.0);
}

}  // namespace
}  // namespace tgboa::plan
