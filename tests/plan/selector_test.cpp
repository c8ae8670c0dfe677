#include <gtest/gtest.h>

#include "tgboa/plan/trajectory_planner.hpp"

namespace tgboa::plan {
namespace {

struct Fixture {
  vision::RegionGrid grid{640, 480, 4, 4};
  vision::Occupancy occ;
  Fixture() {
    occ.region_count = grid.region_count();
    for (int i = 0; i < occ.region_count; ++i) occ.free[static_cast<std::size_t>(i)] = true;
    occ.free_count = occ.region_count;
  }
  void block(std::initializer_list<int> ids) {
    for (const int id : ids) occ.free[static_cast<std::size_t>(id - 1)] = false;
  }
};

TEST(RegionSelector, PrefersTheGoalDirection) {
  Fixture f;
  PlanParams p;
  TrajectoryPlanner planner(p, CameraParams{}, f.grid);
  EXPECT_EQ(planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(), 1);
  p.goal_direction = {10, 2.4, 0.613};  // towards R7
  TrajectoryPlanner towards_r7(p, CameraParams{}, f.grid);
  EXPECT_EQ(towards_r7.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(), 7);
}

TEST(RegionSelector, ClearanceBreaksNearTies) {
  // Experiment 1: R1 blocked; R4 and R5 are equally close to straight ahead.
  Fixture f;
  f.block({1, 9, 10, 11, 12, 13});
  TrajectoryPlanner planner(PlanParams{}, CameraParams{}, f.grid);
  const Plan tie = planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1);
  EXPECT_EQ(tie.selected_id(), 4);  // exact tie: the lower id
  f.block({6});                     // R5 now has a blocked neighbour, R4 none more
  const Plan p = planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1);
  EXPECT_EQ(p.selected_id(), 4);
  f.occ.free[5] = true;
  f.block({3});  // now R4 has the extra blocked neighbour
  EXPECT_EQ(planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(), 5);
}

TEST(RegionSelector, PicksR4InExperiment3WhereR4R5AndR11TieExactly) {
  // Table 5: R1 and R8 blocked. R4, R5, R10, R11 are 11.3 deg off axis; R10
  // also touches the blocked R8, so R4, R5 and R11 tie and the lowest id wins.
  Fixture f;
  f.block({1, 8});
  TrajectoryPlanner planner(PlanParams{}, CameraParams{}, f.grid);
  EXPECT_EQ(planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(), 4);
  f.block({4});  // R5 now touches R4 too; R11 still touches only R1
  EXPECT_EQ(planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(), 11);
}

TEST(RegionSelector, HysteresisKeepsTheCurrentRegionOnNearTies) {
  Fixture f;
  f.block({1, 9, 10, 11, 12, 13});
  TrajectoryPlanner planner(PlanParams{}, CameraParams{}, f.grid);
  EXPECT_EQ(planner.plan(f.occ, Eigen::Vector3d::Zero(), 0, 4).selected_id(), 5);  // flying R5: stay
  // ...but not when the current region is much worse (R7 at 13.9 deg vs 11.3).
  PlanParams weak;
  weak.hysteresis_rad = 0.01;
  TrajectoryPlanner p2(weak, CameraParams{}, f.grid);
  EXPECT_EQ(p2.plan(f.occ, Eigen::Vector3d::Zero(), 0, 6).selected_id(), 4);
}

TEST(RegionSelector, HoldsWhenNothingIsFreeAndHonoursForcedChoices) {
  Fixture f;
  TrajectoryPlanner planner(PlanParams{}, CameraParams{}, f.grid);
  const Plan forced = planner.plan(f.occ, Eigen::Vector3d::Zero(), 12, -1);
  EXPECT_EQ(forced.selected_id(), 12);
  EXPECT_EQ(forced.reason, SelectionReason::kForced);
  f.block({12});
  const Plan refused = planner.plan(f.occ, Eigen::Vector3d::Zero(), 12, -1);
  EXPECT_EQ(refused.kind, PlanKind::kHold);
  EXPECT_EQ(refused.reason, SelectionReason::kForcedBlocked);
  for (int i = 1; i <= 13; ++i) f.block({i});
  const Plan hold = planner.plan(f.occ, Eigen::Vector3d(1, 2, 3), 0, -1);
  EXPECT_EQ(hold.kind, PlanKind::kHold);
  EXPECT_EQ(hold.selected_index, -1);
  EXPECT_EQ(hold.reason, SelectionReason::kNoFreeRegion);
  EXPECT_EQ(hold.trajectory.waypoints_m[0], Eigen::Vector3d(1, 2, 3));  // hover where it is
}

TEST(RegionSelector, IsDeterministic) {
  Fixture f;
  f.block({1, 2, 13});
  TrajectoryPlanner a(PlanParams{}, CameraParams{}, f.grid);
  TrajectoryPlanner b(PlanParams{}, CameraParams{}, f.grid);
  for (int n = 0; n < 5; ++n) {
    EXPECT_EQ(a.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id(),
              b.plan(f.occ, Eigen::Vector3d::Zero(), 0, -1).selected_id());
  }
}

}  // namespace
}  // namespace tgboa::plan
