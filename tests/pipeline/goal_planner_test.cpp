// GoalPlanner over the real 640x480 region grid and trajectory planner of the
// default profile. Geometry used below (d = 10 m, fx = 1000, fy = 979.59):
// R1 (centre) aims at (10, 0, 0); R7 (row 1) ends 0.61 m higher; R10 (row 3)
// ends 1.84 m lower. The goal straight ahead at depth x is seen in R1.

#include <gtest/gtest.h>

#include <initializer_list>
#include <numbers>
#include <optional>

#include "tgboa/pipeline/goal_planner.hpp"

namespace tgboa::pipeline {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

vision::Occupancy free_except(std::initializer_list<int> blocked_ids) {
  vision::Occupancy o;
  o.region_count = 13;
  o.free_count = 13;
  for (int i = 0; i < 13; ++i) o.free[static_cast<std::size_t>(i)] = true;
  for (const int id : blocked_ids) {
    o.free[static_cast<std::size_t>(id - 1)] = false;
    --o.free_count;
  }
  return o;
}

vision::Occupancy only_free(std::initializer_list<int> free_ids) {
  vision::Occupancy o;
  o.region_count = 13;
  for (const int id : free_ids) {
    o.free[static_cast<std::size_t>(id - 1)] = true;
    ++o.free_count;
  }
  return o;
}

VehicleSnapshot at(const Eigen::Vector3d& p_world_m, double yaw_rad = 0.0) {
  VehicleSnapshot v;
  v.p_world_m = p_world_m;
  v.euler_rad = Eigen::Vector3d(0.0, 0.0, yaw_rad);
  return v;
}

void expect_vector_near(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected) {
  EXPECT_NEAR(actual.x(), expected.x(), 1e-9);
  EXPECT_NEAR(actual.y(), expected.y(), 1e-9);
  EXPECT_NEAR(actual.z(), expected.z(), 1e-9);
}

// The default profile's settings; each test changes only what it is about.
class GoalPlannerTest : public ::testing::Test {
 protected:
  PipelineParams pipeline_;
  plan::PlanParams plan_;
  plan::CameraParams camera_;
  vision::VisionParams vision_;
  vision::RegionGrid grid_{640, 480, vision_.grid_rows, vision_.grid_cols};
  plan::TrajectoryPlanner planner_{plan_, camera_, grid_};

  GoalPlanner make(const Eigen::Vector3d& goal_world_m, int forced_region_id = 0) const {
    return GoalPlanner(pipeline_, plan_, forced_region_id, goal_world_m);
  }
  GoalPlanner::Decision step(GoalPlanner& g, const vision::Occupancy& o, const std::optional<VehicleSnapshot>& v,
                             std::int64_t pts_ns = 0) {
    return g.update(o, planner_, grid_, v, pts_ns);
  }
};

TEST_F(GoalPlannerTest, FloorMaskingRemovesARegionWhoseTargetIsBelowTheFloorAndKeepsOthers) {
  const vision::Occupancy seen = only_free({7, 10});
  // High up, R10 (1.84 m down) stays above the 0.5 m floor and, nearer the
  // level goal direction than R7, is chosen.
  GoalPlanner high = make({100.0, 0.0, 5.0});
  const auto h = step(high, seen, at({0.0, 0.0, 5.0}));
  EXPECT_EQ(h.selected_region, 10);
  EXPECT_EQ(h.flown_region, 10);

  // At 1.5 m, R10 would end at -0.34 m: masked, and R7 (ending at 2.1 m) is flown.
  GoalPlanner low = make({100.0, 0.0, 1.5});
  const auto l = step(low, seen, at({0.0, 0.0, 1.5}));
  EXPECT_EQ(l.selected_region, 7);
  EXPECT_EQ(l.flown_region, 7);
  EXPECT_TRUE(seen.is_free(9)) << "the caller's occupancy (the frame record) is what vision saw";

  // With R10 the only free region, the low vehicle holds rather than fly it.
  GoalPlanner only = make({100.0, 0.0, 1.5});
  const auto o = step(only, only_free({10}), at({0.0, 0.0, 1.5}));
  EXPECT_EQ(o.selected_region, 0);
  EXPECT_EQ(o.flown_region, 0);
  EXPECT_EQ(o.plan.kind, plan::ReferencePlan::Kind::kHold);
}

TEST_F(GoalPlannerTest, GoalNearAndItsRegionFreeFliesStraightToIt) {
  GoalPlanner g = make({3.0, 0.0, 2.0});
  const auto first = step(g, free_except({}), at({0.0, 0.0, 2.0}));
  EXPECT_EQ(first.flown_region, 1);
  EXPECT_TRUE(first.restart);
  EXPECT_FALSE(first.escape);
  EXPECT_EQ(first.plan.kind, plan::ReferencePlan::Kind::kTrajectory);
  EXPECT_EQ(first.plan.region, 1);
  EXPECT_EQ(first.plan.waypoint_count, plan_.waypoint_count);
  expect_vector_near(first.plan.vector_m, {3.0, 0.0, 0.0});

  // Still approaching on the next frame: no restart of the same approach.
  const auto second = step(g, free_except({}), at({0.5, 0.0, 2.0}));
  EXPECT_FALSE(second.restart);
  expect_vector_near(second.plan.vector_m, {2.5, 0.0, 0.0});
}

TEST_F(GoalPlannerTest, TheGoalIsSeenInTheLevelBodyFrame) {
  // Facing +y (yaw 90 deg), the goal 3 m along +y is straight ahead.
  GoalPlanner g = make({0.0, 3.0, 2.0});
  const auto d = step(g, free_except({}), at({0.0, 0.0, 2.0}, std::numbers::pi / 2.0));
  EXPECT_EQ(d.flown_region, 1);
  expect_vector_near(d.plan.vector_m, {3.0, 0.0, 0.0});
}

TEST_F(GoalPlannerTest, TheFinalApproachIsLevelledOffAtTheFloor) {
  // The goal 0.4 m below, still in R1, with the vehicle 0.7 m up: the vector
  // stops at the 0.5 m floor (0.2 m down), not at the goal.
  GoalPlanner g = make({3.5, 0.0, 0.3});
  const auto d = step(g, free_except({}), at({0.0, 0.0, 0.7}));
  EXPECT_EQ(d.flown_region, 1);
  expect_vector_near(d.plan.vector_m, {3.5, 0.0, -0.2});
}

TEST_F(GoalPlannerTest, GoalNearButItsRegionBlockedFliesARegionStoppingAtTheGoalDepth) {
  GoalPlanner g = make({3.0, 0.0, 2.0});
  const auto d = step(g, free_except({1}), at({0.0, 0.0, 2.0}));
  EXPECT_NE(d.flown_region, 1);
  EXPECT_GT(d.flown_region, 0);
  EXPECT_EQ(d.flown_region, d.selected_region);
  EXPECT_FALSE(d.restart);
  expect_vector_near(d.plan.vector_m, planner_.target_m(d.flown_region - 1) * 0.3);
}

TEST_F(GoalPlannerTest, GoalJustBehindIsApproachedEvenWithNothingFree) {
  GoalPlanner g = make({-1.0, 0.0, 2.0});
  const auto d = step(g, only_free({}), at({0.0, 0.0, 2.0}));
  EXPECT_EQ(d.selected_region, 0);
  EXPECT_EQ(d.flown_region, 1) << "a hold (region 0) would stop the controller short of the goal";
  EXPECT_TRUE(d.restart);
  EXPECT_FALSE(d.escape);
  EXPECT_EQ(d.plan.kind, plan::ReferencePlan::Kind::kTrajectory);
  expect_vector_near(d.plan.vector_m, {-1.0, 0.0, 0.0});

  // With regions free, the approach keeps the flown region's id.
  GoalPlanner flying = make({-1.0, 0.0, 2.0});
  const auto f = step(flying, free_except({}), at({0.0, 0.0, 2.0}));
  EXPECT_GT(f.selected_region, 0);
  EXPECT_EQ(f.flown_region, f.selected_region);
  expect_vector_near(f.plan.vector_m, {-1.0, 0.0, 0.0});
}

TEST_F(GoalPlannerTest, AGoalNearerThanThePlanningDistanceScalesTheVectorToItsDepth) {
  // 6 m ahead: beyond final_approach_m (4 m), nearer than d (10 m).
  GoalPlanner ahead = make({6.0, 0.0, 2.0});
  const auto a = step(ahead, free_except({}), at({0.0, 0.0, 2.0}));
  EXPECT_EQ(a.flown_region, 1);
  EXPECT_FALSE(a.restart);
  expect_vector_near(a.plan.vector_m, {6.0, 0.0, 0.0});

  // Another region keeps its direction and stops at the same depth.
  GoalPlanner side = make({6.0, 0.0, 2.0});
  const auto s = step(side, free_except({1}), at({0.0, 0.0, 2.0}));
  ASSERT_GT(s.flown_region, 1);
  expect_vector_near(s.plan.vector_m, planner_.target_m(s.flown_region - 1) * 0.6);

  // Far away: the region's full vector.
  GoalPlanner far = make({100.0, 0.0, 2.0});
  expect_vector_near(step(far, free_except({}), at({0.0, 0.0, 2.0})).plan.vector_m, planner_.target_m(0));

  // Behind but out of approach range: never shorter than 0.5 m ahead.
  GoalPlanner behind = make({-10.0, 0.0, 2.0});
  const auto b = step(behind, free_except({}), at({0.0, 0.0, 2.0}));
  ASSERT_GT(b.flown_region, 0);
  EXPECT_NEAR(b.plan.vector_m.x(), 0.5, 1e-9);
}

TEST_F(GoalPlannerTest, HoldsWhenNothingIsFreeAndEscapesAfterEscapeAfterSOfStreamTime) {
  pipeline_.escape_after_s = 2.0;  // the demo profile's value
  GoalPlanner g = make({100.0, 0.0, 2.0});
  const auto none = only_free({});
  const auto v = at({0.0, 0.0, 2.0});
  for (const std::int64_t pts_ns : {std::int64_t{0}, kS, 2 * kS - 1}) {
    const auto d = step(g, none, v, pts_ns);
    EXPECT_EQ(d.plan.kind, plan::ReferencePlan::Kind::kHold) << pts_ns;
    EXPECT_EQ(d.flown_region, 0) << pts_ns;
    EXPECT_FALSE(d.escape) << pts_ns;
  }
  const auto e = step(g, none, v, 2 * kS);
  EXPECT_TRUE(e.escape);
  EXPECT_EQ(e.flown_region, 0);
  EXPECT_EQ(e.plan.kind, plan::ReferencePlan::Kind::kTrajectory);
  EXPECT_EQ(e.plan.waypoint_count, 1);
  expect_vector_near(e.plan.vector_m, {-pipeline_.escape_backoff_m, 0.0, pipeline_.escape_climb_m});

  // The timer restarts at the escape: the next one is escape_after_s later.
  EXPECT_FALSE(step(g, none, v, 3 * kS).escape);
  EXPECT_TRUE(step(g, none, v, 4 * kS).escape);
}

TEST_F(GoalPlannerTest, WithEscapeAfterSZeroItHoldsForEver) {
  ASSERT_EQ(pipeline_.escape_after_s, 0.0) << "the paper profile never escapes";
  GoalPlanner g = make({100.0, 0.0, 2.0});
  for (std::int64_t s = 0; s <= 100; ++s) {
    const auto d = step(g, only_free({}), at({0.0, 0.0, 2.0}), s * kS);
    EXPECT_FALSE(d.escape) << s;
    EXPECT_EQ(d.plan.kind, plan::ReferencePlan::Kind::kHold) << s;
  }
}

TEST_F(GoalPlannerTest, NotAimingItIsThePlannerAndReplanPolicyOfThePaper) {
  // A goal 3 m ahead would be approached if aimed at; without a snapshot it is ignored.
  GoalPlanner g = make({3.0, 0.0, 2.0});
  plan::TrajectoryPlanner reference_planner(plan_, camera_, grid_);
  ReplanPolicy reference(pipeline_.replan_confirm_frames, pipeline_.replan == ReplanMode::kBetter,
                         static_cast<std::int64_t>(pipeline_.better_dwell_s * 1e9));
  const vision::Occupancy frames[] = {free_except({}),  free_except({1}), free_except({1}), free_except({1}),
                                      only_free({}),    only_free({}),    only_free({}),    free_except({1, 2}),
                                      free_except({1, 2}), free_except({}), only_free({10}), only_free({10})};
  std::int64_t pts_ns = 0;
  int switches = 0;
  for (const vision::Occupancy& o : frames) {
    const plan::Plan choice = reference_planner.plan(o, Eigen::Vector3d::Zero(), 0, reference.current_index());
    const ReplanPolicy::Decision expected = reference.update(o, choice.selected_index, pts_ns);
    const auto d = step(g, o, std::nullopt, pts_ns);
    EXPECT_EQ(d.selected_region, choice.kind == plan::PlanKind::kGo ? choice.selected_id() : 0) << pts_ns;
    EXPECT_EQ(d.flown_region, expected.flown_index + 1) << pts_ns;
    EXPECT_EQ(d.switched, expected.switched) << pts_ns;
    EXPECT_FALSE(d.restart) << pts_ns;
    EXPECT_FALSE(d.escape) << pts_ns;
    if (expected.flown_index >= 0) {
      EXPECT_EQ(d.plan.kind, plan::ReferencePlan::Kind::kTrajectory) << pts_ns;
      EXPECT_EQ(d.plan.region, expected.flown_index + 1) << pts_ns;
      expect_vector_near(d.plan.vector_m, planner_.target_m(expected.flown_index));  // not scaled to the goal
    } else {
      EXPECT_EQ(d.plan.kind, plan::ReferencePlan::Kind::kHold) << pts_ns;
    }
    switches += expected.switched ? 1 : 0;
    pts_ns += kS / 90;
  }
  EXPECT_GE(switches, 4) << "the sequence should exercise replanning, hold and leaving hold";
  // No pose, no floor masking: R10 (1.84 m down) is flown.
  EXPECT_EQ(g.current_index(), 9);
}

TEST_F(GoalPlannerTest, AForcedRegionIsFlownWhenFree) {
  GoalPlanner g = make({100.0, 0.0, 2.0}, /*forced_region_id=*/7);
  EXPECT_EQ(step(g, free_except({}), std::nullopt).flown_region, 7);
}

}  // namespace
}  // namespace tgboa::pipeline
