// Plans into setpoints (PlanFollower) and the camera's free set into
// OBSTACLE_DISTANCE cells, with expected values worked out by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "tgboa/autopilot/obstacle_cells.hpp"
#include "tgboa/autopilot/plan_follower.hpp"

namespace tgboa::autopilot {
namespace {

using mavlink::SetPositionTargetLocalNed;

pipeline::PlanMessage trajectory(int region, const Eigen::Vector3d& v_body) {
  pipeline::PlanMessage m;
  m.flown_region = region;
  m.plan = plan::ReferencePlan::from_vector(v_body, 1, 5.0, region);
  return m;
}

Pose pose_at(const Eigen::Vector3d& p, double yaw_flu_rad) {
  Pose pose;
  pose.p_world_m = p;
  pose.euler_rad = {0, 0, yaw_flu_rad};
  return pose;
}

TEST(PlanFollower, VelocityAlongThePlanFromTheCapturePoseInNed) {
  MavlinkParams params;
  PlanFollower f(params, 2.0);
  // Facing east (FLU yaw -90 deg); the region straight ahead, 10 m.
  const Pose capture = pose_at({0, 0, 5}, -M_PI / 2);
  EXPECT_EQ(f.apply(trajectory(1, {10, 0, 0}), capture, capture), PlanFollower::Change::kReplan);
  const SetPositionTargetLocalNed sp = f.setpoint(capture, true);
  EXPECT_EQ(sp.type_mask, SetPositionTargetLocalNed::kVelocityYaw);
  EXPECT_EQ(sp.type_mask, 2503);  // the 3527 (velocity only) family, with yaw
  EXPECT_EQ(sp.coordinate_frame, mavlink::mav::kFrameLocalNed);
  EXPECT_NEAR(sp.vx, 0.0, 1e-6);  // north
  EXPECT_NEAR(sp.vy, 2.0, 1e-6);  // east at the reference speed
  EXPECT_NEAR(sp.vz, 0.0, 1e-6);
  EXPECT_NEAR(sp.yaw, M_PI / 2, 1e-6);  // NED yaw east
  EXPECT_FALSE(f.holding(true));
}

TEST(PlanFollower, TheCapturePoseNotTheCurrentOneFixesTheDirection) {
  MavlinkParams params;
  PlanFollower f(params, 1.0);
  // The frame was seen facing north; the vehicle has since turned east and
  // moved: the plan's end stays 10 m north of where the frame was taken.
  const Pose capture = pose_at({0, 0, 5}, 0.0);
  const Pose now = pose_at({0, 0, 5}, -M_PI / 2);
  (void)f.apply(trajectory(1, {10, 0, 0}), capture, now);
  EXPECT_TRUE(f.target_world_m().isApprox(Eigen::Vector3d(10, 0, 5), 1e-12));
  const SetPositionTargetLocalNed sp = f.setpoint(now, true);
  EXPECT_NEAR(sp.vx, 1.0, 1e-6);
  EXPECT_NEAR(sp.vy, 0.0, 1e-6);
}

TEST(PlanFollower, SlowsToTheEndAndReplansAfterArriving) {
  MavlinkParams params;
  params.approach_gain_1_s = 1.0;
  PlanFollower f(params, 2.0);
  const Pose start = pose_at({0, 0, 5}, 0.0);
  (void)f.apply(trajectory(3, {4, 0, 0}), start, start);
  EXPECT_NEAR(f.setpoint(pose_at({3.5, 0, 5}, 0), true).vx, 0.5, 1e-6);  // 0.5 m left at 1/s
  // Same region again, not arrived: the trajectory continues (no replan).
  EXPECT_EQ(f.apply(trajectory(3, {4, 0, 0}), pose_at({1, 0, 5}, 0), pose_at({1, 0, 5}, 0)),
            PlanFollower::Change::kNone);
  // Arrived: the next plan of the region starts from there.
  const Pose end = pose_at({4, 0, 5}, 0.0);
  EXPECT_EQ(f.apply(trajectory(3, {4, 0, 0}), end, end), PlanFollower::Change::kReplan);
  EXPECT_TRUE(f.target_world_m().isApprox(Eigen::Vector3d(8, 0, 5), 1e-12));
  EXPECT_EQ(f.replans(), 2u);
}

TEST(PlanFollower, PositionSetpointsAreThePlansEnd) {
  MavlinkParams params;
  params.setpoint = SetpointKind::kPosition;
  PlanFollower f(params, 2.0);
  const Pose start = pose_at({1, 2, 5}, 0.0);
  (void)f.apply(trajectory(2, {10, 3, 1}), start, start);  // 3 m left, 1 m up
  const SetPositionTargetLocalNed sp = f.setpoint(start, true);
  EXPECT_EQ(sp.type_mask, 2552);  // the 3576 family, with yaw
  EXPECT_NEAR(sp.x, 11.0, 1e-5);
  EXPECT_NEAR(sp.y, -5.0, 1e-5);  // 5 m left of north = 5 m west
  EXPECT_NEAR(sp.z, -6.0, 1e-5);  // 6 m up
}

TEST(PlanFollower, HoldsAreLatchedAndNotEngagedHoldsAtTheReportedPose) {
  MavlinkParams params;
  PlanFollower f(params, 2.0);
  const Pose here = pose_at({2, 0, 5}, 0.0);
  pipeline::PlanMessage hold;
  EXPECT_EQ(f.apply(hold, here, here), PlanFollower::Change::kHold);
  const SetPositionTargetLocalNed sp = f.setpoint(pose_at({2.5, 0, 5}, 0.0), true);
  EXPECT_EQ(sp.type_mask, SetPositionTargetLocalNed::kPositionYaw);
  EXPECT_NEAR(sp.x, 2.0, 1e-6);  // where the hold began, not where the vehicle drifted
  EXPECT_TRUE(f.holding(true));
  // Not engaged (the pilot has not switched to OFFBOARD): hold where it is now.
  (void)f.apply(trajectory(1, {10, 0, 0}), here, here);
  const SetPositionTargetLocalNed idle = f.setpoint(pose_at({2.5, 1, 5}, 0.0), false);
  EXPECT_EQ(idle.type_mask, SetPositionTargetLocalNed::kPositionYaw);
  EXPECT_NEAR(idle.x, 2.5, 1e-6);
  EXPECT_NEAR(idle.y, -1.0, 1e-6);
  EXPECT_TRUE(f.holding(false));
}

TEST(PlanFollower, StaleThenResumed) {
  MavlinkParams params;
  PlanFollower f(params, 2.0);
  const Pose p = pose_at({0, 0, 5}, 0.0);
  (void)f.apply(trajectory(1, {10, 0, 0}), p, p);
  f.mark_stale(pose_at({1, 0, 5}, 0.0));
  EXPECT_EQ(f.mode(), pipeline::FlightMode::kStale);
  EXPECT_NEAR(f.setpoint(pose_at({1.2, 0, 5}, 0.0), true).x, 1.0, 1e-6);
  EXPECT_EQ(f.apply(trajectory(1, {10, 0, 0}), p, p), PlanFollower::Change::kResumed);
  EXPECT_EQ(f.mode(), pipeline::FlightMode::kFlying);
}

TEST(ObstacleCells, BlockedColumnsAtThePlanningDistanceFreeBeyondUnknownOutside) {
  // 640 x 480, fx 1000: the view spans atan(320/1000) = 17.74 deg each side,
  // so cells centred at -15, -10, ..., 15 deg (7 cells) are in view.
  const vision::RegionGrid grid(640, 480, 4, 4);
  const plan::CameraModel camera(plan::CameraParams{}, 640, 480);
  ObstacleCellSettings s;
  s.planning_distance_m = 10.0;
  std::uint64_t all_free[1] = {(std::uint64_t{1} << grid.region_count()) - 1};
  mavlink::ObstacleDistance od = obstacle_distance(grid, camera, all_free, grid.region_count(), s, 42);
  EXPECT_EQ(od.frame, mavlink::mav::kFrameBodyFrd);
  EXPECT_FLOAT_EQ(od.angle_offset, -15.0f);
  EXPECT_FLOAT_EQ(od.increment_f, 5.0f);
  EXPECT_EQ(od.increment, 5);
  EXPECT_EQ(od.max_distance, 1000);
  EXPECT_EQ(od.min_distance, 20);
  EXPECT_EQ(od.time_usec, 42u);
  for (int c = 0; c < 7; ++c) EXPECT_EQ(od.distances[static_cast<std::size_t>(c)], 1001) << c;
  for (std::size_t c = 7; c < 72; ++c) EXPECT_EQ(od.distances[c], 65535) << c;

  // Block only the regions that touch the rightmost image column: the
  // cells whose span reaches past the angle of that region's left edge.
  std::uint64_t right_blocked[1] = {all_free[0]};
  double left_edge_deg = 90.0;
  for (int i = 0; i < grid.region_count(); ++i) {
    const vision::PixelRect& r = grid.region(i).rect;
    if (r.x_px + r.width_px == 640) {
      right_blocked[0] &= ~(std::uint64_t{1} << i);
      left_edge_deg = std::min(left_edge_deg, std::atan((r.x_px - 320.0) / 1000.0) * 57.29577951308232);
    }
  }
  od = obstacle_distance(grid, camera, right_blocked, grid.region_count(), s, 0);
  for (int c = 0; c < 7; ++c) {
    const double hi = -15.0 + 5.0 * c + 2.5;
    EXPECT_EQ(od.distances[static_cast<std::size_t>(c)], hi > left_edge_deg ? 1000 : 1001) << c;
  }
  EXPECT_EQ(od.distances[6], 1000);
  EXPECT_EQ(od.distances[0], 1001);
}

}  // namespace
}  // namespace tgboa::autopilot
