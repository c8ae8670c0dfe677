// References for the controller: the paper's held points, minimum-jerk
// segments and the segment queue.

#include <gtest/gtest.h>

#include <cmath>

#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/plan/reference_plan.hpp"
#include "tgboa/plan/reference_queue.hpp"
#include "tgboa/plan/reference_segment.hpp"

namespace tgboa::plan {
namespace {

constexpr double kTol = 1e-9;

TEST(ReferencePlan, DiscretisesTheVectorIntoFivePointsAsSectionThreeOne) {
  const auto plan = ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 5.0, 7);
  ASSERT_EQ(plan.waypoint_count, 5);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d expected = (i + 1) / 5.0 * Eigen::Vector3d(10.0, 2.4, 0.613);
    EXPECT_LT((plan.waypoints_m[static_cast<std::size_t>(i)] - expected).norm(), kTol);
  }
  EXPECT_DOUBLE_EQ(plan.duration_s(), 25.0);
}

TEST(ReferenceSegment, MinimumJerkMeetsAllBoundaryConditionsExactly) {
  const Eigen::Vector3d p0(1.0, -2.0, 0.5), v0(0.3, 0.0, -0.2), a0(0.1, -0.4, 0.0);
  const Eigen::Vector3d p1(3.0, 0.4, -1.0), v1(0.0, 0.5, 0.0), a1(0.0, 0.0, 0.2);
  const auto s = ReferenceSegment::min_jerk(p0, v0, a0, p1, v1, a1, 2.0, 3.0);
  const auto start = s.sample(2.0);
  const auto end = s.sample(5.0);
  EXPECT_LT((start.position_m - p0).norm(), kTol);
  EXPECT_LT((start.velocity_m_s - v0).norm(), kTol);
  EXPECT_LT((start.acceleration_m_s2 - a0).norm(), kTol);
  EXPECT_LT((end.position_m - p1).norm(), kTol);
  EXPECT_LT((end.velocity_m_s - v1).norm(), kTol);
  EXPECT_LT((end.acceleration_m_s2 - a1).norm(), kTol);
}

TEST(ReferenceSegment, DerivativesAreConsistentWithThePosition) {
  const auto s = ReferenceSegment::min_jerk(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                            Eigen::Vector3d(2.0, 0.48, 0.1226), Eigen::Vector3d::Zero(),
                                            Eigen::Vector3d::Zero(), 0.0, 3.0);
  const double h = 1e-5;
  for (double t : {0.3, 1.1, 1.5, 2.7}) {
    const auto m = s.sample(t - h);
    const auto c = s.sample(t);
    const auto p = s.sample(t + h);
    EXPECT_LT((c.velocity_m_s - (p.position_m - m.position_m) / (2 * h)).norm(), 1e-6);
    EXPECT_LT((c.acceleration_m_s2 - (p.velocity_m_s - m.velocity_m_s) / (2 * h)).norm(), 1e-6);
  }
  // Rest-to-rest minimum jerk peaks at 15/8 of the mean speed, half-way.
  EXPECT_NEAR(s.sample(1.5).velocity_m_s.x(), 15.0 / 8.0 * 2.0 / 3.0, 1e-9);
}

TEST(ReferenceQueue, StepsModeHoldsEachPointForHoldSeconds) {
  ReferenceQueue q(ReferenceParams{});
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(10.0, 0.0, 0.0), 5, 5.0), 0.0, {});
  for (int i = 0; i < 5; ++i) {
    for (double dt : {0.0, 2.5, 4.999}) {
      const auto r = q.sample(5.0 * i + dt);
      EXPECT_NEAR(r.position_m.x(), 2.0 * (i + 1), kTol) << "t = " << 5.0 * i + dt;
      EXPECT_EQ(r.velocity_m_s.norm(), 0.0);
      EXPECT_EQ(r.waypoint_index, i);
    }
  }
  // After 25 s: hold the last point.
  const auto r = q.sample(100.0);
  EXPECT_NEAR(r.position_m.x(), 10.0, kTol);
  EXPECT_EQ(r.waypoint_index, 4);
  EXPECT_TRUE(q.empty());
}

TEST(ReferenceQueue, NewPlanStartsFromTheCurrentPositionWhileFlying) {
  ReferenceParams params;
  params.mode = ReferenceMode::kSmooth;
  ReferenceQueue q(params);
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 5.0), 0.0, {});
  (void)q.sample(7.2);
  // Mid-flight the vehicle is somewhere, moving; the next plan starts there.
  ReferenceQueue::Start start;
  start.position_m = Eigen::Vector3d(3.1, 0.7, 0.2);
  start.velocity_m_s = Eigen::Vector3d(0.4, 0.1, 0.0);
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(10.0, 0.0, 0.0), 5, 5.0), 7.2, start);
  const auto r = q.sample(7.2);
  EXPECT_LT((r.position_m - start.position_m).norm(), kTol);
  EXPECT_LT((r.velocity_m_s - start.velocity_m_s).norm(), kTol);  // no jump in the reference
  EXPECT_EQ(r.waypoint_index, 5);                                  // indices continue
  const auto first = q.sample(7.2 + params.move_s);
  EXPECT_LT((first.position_m - (start.position_m + Eigen::Vector3d(2.0, 0.0, 0.0))).norm(), kTol);
  const auto last = q.sample(7.2 + 25.0);
  EXPECT_LT((last.position_m - (start.position_m + Eigen::Vector3d(10.0, 0.0, 0.0))).norm(), kTol);
}

TEST(ReferenceQueue, CruiseFliesTheVectorAtCruiseSpeedFromTheCurrentVelocity) {
  ReferenceParams params;
  params.mode = ReferenceMode::kCruise;
  params.cruise_speed_m_s = 2.0;
  params.cruise_blend_s = 1.0;
  ReferenceQueue q(params);
  ReferenceQueue::Start start;
  start.position_m = Eigen::Vector3d(1.0, 2.0, 1.5);
  start.velocity_m_s = Eigen::Vector3d(0.0, 1.0, 0.0);  // moving sideways when the plan starts
  const Eigen::Vector3d v(10.0, 0.0, 0.0);
  q.start_plan(ReferencePlan::from_vector(v, 5, 5.0), 3.0, start);
  const auto r0 = q.sample(3.0);
  EXPECT_LT((r0.position_m - start.position_m).norm(), kTol);
  EXPECT_LT((r0.velocity_m_s - start.velocity_m_s).norm(), kTol);  // blended, no jump
  // After the blend: on the line at cruise speed.
  const auto mid = q.sample(3.0 + 2.5);
  EXPECT_NEAR(mid.velocity_m_s.x(), 2.0, 1e-9);
  EXPECT_NEAR(mid.velocity_m_s.y(), 0.0, 1e-9);
  EXPECT_NEAR(mid.acceleration_m_s2.norm(), 0.0, 1e-9);
  // Accelerating from 0 along the line covers 1 m in the blend, decelerating 1 m: 8 m at 2 m/s = 4 s.
  EXPECT_NEAR(q.end_s(), 3.0 + 1.0 + 4.0 + 1.0, 1e-9);
  const auto end = q.sample(q.end_s() + 1.0);
  EXPECT_LT((end.position_m - (start.position_m + v)).norm(), kTol);
  EXPECT_LT(end.velocity_m_s.norm(), kTol);
}

TEST(ReferenceQueue, CruiseOnAVectorTooShortForBothBlendsIsOneMoveToRest) {
  ReferenceParams params;
  params.mode = ReferenceMode::kCruise;
  ReferenceQueue q(params);
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(0.0, 0.0, 1.0), 1, 5.0), 0.0, {});
  EXPECT_EQ(q.size(), 1);
  EXPECT_NEAR(q.end_s(), 1.0, 1e-9);  // max(blend, 2 * 1 m / 2 m/s)
  EXPECT_LT((q.sample(2.0).position_m - Eigen::Vector3d(0.0, 0.0, 1.0)).norm(), kTol);
}

TEST(ReferenceQueue, PlanOffsetsAreRotatedByTheStartYaw) {
  ReferenceQueue q(ReferenceParams{});
  ReferenceQueue::Start start;
  start.position_m = Eigen::Vector3d(1.0, 1.0, 0.0);
  start.yaw_rad = std::acos(-1.0) / 2.0;  // facing +y
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(5.0, 0.0, 0.0), 1, 5.0), 0.0, start);
  EXPECT_LT((q.sample(1.0).position_m - Eigen::Vector3d(1.0, 6.0, 0.0)).norm(), 1e-9);
}

TEST(ReferenceQueue, HoldPlanHoversAtTheStart) {
  ReferenceQueue q(ReferenceParams{});
  ReferenceQueue::Start start;
  start.position_m = Eigen::Vector3d(4.0, -1.0, 2.0);
  q.start_plan(ReferencePlan::hold(), 3.0, start);
  const auto r = q.sample(50.0);
  EXPECT_LT((r.position_m - start.position_m).norm(), kTol);
  EXPECT_EQ(r.waypoint_index, -1);
}

TEST(ReferenceQueue, PushFailsWithoutSideEffectsWhenFull) {
  ReferenceQueue q(ReferenceParams{});
  q.hold_at(Eigen::Vector3d::Zero());
  for (int i = 0; i < ReferenceQueue::kCapacity; ++i) {
    ASSERT_TRUE(q.push(ReferenceSegment::hold(Eigen::Vector3d(i, 0, 0), i, 1.0)));
  }
  EXPECT_FALSE(q.push(ReferenceSegment::hold(Eigen::Vector3d(-1, 0, 0), 1000, 1.0)));
  EXPECT_EQ(q.size(), ReferenceQueue::kCapacity);
  EXPECT_NEAR(q.sample(0.5).position_m.x(), 0.0, kTol);
  EXPECT_NEAR(q.sample(10.5).position_m.x(), 10.0, kTol);
}

TEST(ReferenceQueue, SmoothPlanWithTheLongestMoveNeverExceedsTheQueue) {
  ReferenceParams params;
  params.mode = ReferenceMode::kSmooth;
  params.move_s = 1.0;
  ReferenceQueue q(params);
  q.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(10.0, 0.0, 0.0), kMaxWaypoints, 2.0), 0.0, {});
  EXPECT_EQ(q.size(), 2 * kMaxWaypoints);
  EXPECT_NEAR(q.sample(2.0 * kMaxWaypoints).position_m.x(), 10.0, kTol);
}

TEST(ReferenceQueue, StartPlanAndSampleDoNotAllocate) {
  // What the 1 kHz control thread calls: no heap allocation, ever.
  ReferenceParams params;
  params.mode = ReferenceMode::kSmooth;
  ReferenceQueue q(params);
  const auto plan = ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 5.0);
  const bench::AllocCounter allocs;
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    q.start_plan(plan, 25.0 * k, {});
    for (int i = 0; i < 25000; ++i) sum += q.sample(25.0 * k + 0.001 * i).position_m.x();
  }
  EXPECT_EQ(allocs.count(), 0u);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace tgboa::plan
