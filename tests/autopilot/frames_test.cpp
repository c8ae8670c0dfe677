// The NED/FRD <-> FLU conversions, checked against rotations built
// independently (Eigen's rotation matrices of the half turn about x).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "tgboa/autopilot/frames.hpp"
#include "tgboa/autopilot/pose_history.hpp"

namespace tgboa::autopilot {
namespace {

const Eigen::Matrix3d kHalfTurnX = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();

TEST(Frames, PositionsAreTheHalfTurnAboutNorth) {
  const Eigen::Vector3d ned(3.0, -2.0, -5.0);  // 3 m north, 2 m west, 5 m up
  const Eigen::Vector3d flu = ned_to_flu(ned);
  EXPECT_TRUE(flu.isApprox(kHalfTurnX * ned, 1e-12));
  EXPECT_DOUBLE_EQ(flu.x(), 3.0);  // x is north
  EXPECT_DOUBLE_EQ(flu.y(), 2.0);  // y left = west
  EXPECT_DOUBLE_EQ(flu.z(), 5.0);  // z up
  EXPECT_TRUE(flu_to_ned(flu).isApprox(ned, 1e-12));
  EXPECT_TRUE(frd_to_flu(Eigen::Vector3d(1, 1, 1)).isApprox(Eigen::Vector3d(1, -1, -1)));
}

TEST(Frames, EulerAnglesMatchTheConjugatedRotation) {
  for (const Eigen::Vector3d& rpy_ned : {Eigen::Vector3d(0.1, -0.2, 0.7), Eigen::Vector3d(-0.3, 0.25, -2.5),
                                        Eigen::Vector3d(0.0, 0.0, M_PI / 2)}) {
    const Eigen::Matrix3d r_ned = quaternion_from_euler(rpy_ned).toRotationMatrix();
    // R_flu = T R_ned T: the body axes and the world axes both turned.
    const Eigen::Matrix3d r_flu_expected = kHalfTurnX * r_ned * kHalfTurnX;
    const Eigen::Matrix3d r_flu = quaternion_from_euler(euler_ned_to_flu(rpy_ned)).toRotationMatrix();
    EXPECT_TRUE(r_flu.isApprox(r_flu_expected, 1e-12)) << rpy_ned.transpose();
    EXPECT_TRUE(euler_flu_to_ned(euler_ned_to_flu(rpy_ned)).isApprox(rpy_ned, 1e-12));
    EXPECT_TRUE(euler_from_quaternion(quaternion_from_euler(rpy_ned)).isApprox(rpy_ned, 1e-9));
  }
}

TEST(Frames, YawEastIsAQuarterTurnClockwise) {
  // Facing east in NED is yaw +90 deg; in FLU (z up) that is -90 deg, and
  // the body x axis points along world -y (east = right of north).
  const Eigen::Vector3d rpy_flu = euler_ned_to_flu({0, 0, M_PI / 2});
  const Eigen::Vector3d forward = quaternion_from_euler(rpy_flu) * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(forward.isApprox(Eigen::Vector3d(0, -1, 0), 1e-12));
  EXPECT_TRUE(flu_to_ned(forward).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));  // east
}

TEST(Frames, MavlinkQuaternionOrderIsWxyz) {
  const Eigen::Quaterniond q = quaternion_from_euler({0.1, 0.2, 0.3});
  const auto m = to_mavlink_quaternion(q);
  EXPECT_FLOAT_EQ(m[0], static_cast<float>(q.w()));
  EXPECT_FLOAT_EQ(m[3], static_cast<float>(q.z()));
  EXPECT_TRUE(from_mavlink_quaternion(m).isApprox(q, 1e-6));
}

TEST(PoseHistory, InterpolatesAndClamps) {
  PoseHistory h;
  Pose a;
  a.t_ns = 1'000'000'000;
  a.p_world_m = {0, 0, 1};
  a.euler_rad = {0, 0, M_PI - 0.1};
  Pose b = a;
  b.t_ns = 1'100'000'000;
  b.p_world_m = {1, 2, 1};
  b.euler_rad = {0, 0, -M_PI + 0.1};  // 0.2 rad further, across the wrap
  h.add(a);
  h.add(b);
  bool clamped = true;
  const Pose mid = h.at(1'050'000'000, &clamped);
  EXPECT_FALSE(clamped);
  EXPECT_TRUE(mid.p_world_m.isApprox(Eigen::Vector3d(0.5, 1.0, 1.0), 1e-12));
  EXPECT_NEAR(std::abs(mid.yaw_rad()), M_PI, 1e-9);  // the short way, not through zero
  EXPECT_TRUE(h.at(0, &clamped).p_world_m.isApprox(a.p_world_m));
  EXPECT_TRUE(clamped);
  EXPECT_TRUE(h.at(2'000'000'000, &clamped).p_world_m.isApprox(b.p_world_m));
  EXPECT_FALSE(clamped);  // newer than the last state: the newest pose is the best known
  Pose old = a;
  old.t_ns = 0;
  h.add(old);  // out of order: ignored
  EXPECT_EQ(h.size(), 2u);
}

TEST(PoseHistory, KeepsTheNewestCapacity) {
  PoseHistory h;
  for (std::size_t i = 0; i < PoseHistory::kCapacity + 10; ++i) {
    Pose p;
    p.t_ns = static_cast<std::int64_t>(i) * 1000;
    p.p_world_m = {static_cast<double>(i), 0, 0};
    h.add(p);
  }
  EXPECT_EQ(h.size(), PoseHistory::kCapacity);
  EXPECT_DOUBLE_EQ(h.oldest().p_world_m.x(), 10.0);
  EXPECT_DOUBLE_EQ(h.at(20'500).p_world_m.x(), 20.5);
}

}  // namespace
}  // namespace tgboa::autopilot
