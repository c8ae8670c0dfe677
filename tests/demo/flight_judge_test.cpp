#include <gtest/gtest.h>

#include <cmath>

#include "tgboa/demo/flight_judge.hpp"

namespace tgboa::demo {
namespace {

world::World one_pole_world() {
  world::World w;
  w.name = "pole";
  w.start_m = {0, 0, 1.5};
  w.goal_m = {20, 0, 1.5};
  w.obstacles.push_back(world::Obstacle::pole(10.0, 0.0, 0.05, 5.0));  // thinner than one sample step
  return w;
}

TEST(FlightJudge, ASampleStepThroughAThinPoleIsACollision) {
  const world::World w = one_pole_world();
  FlightJudge judge(w, 0.25, 1.0, 100.0);
  EXPECT_FALSE(judge.update(0.0, {9.0, 0.0, 1.5}));
  EXPECT_TRUE(judge.update(0.1, {11.0, 0.0, 1.5}));  // neither end touches, the sweep does
  EXPECT_TRUE(judge.outcome().collided);
  EXPECT_FALSE(judge.outcome().success());
  EXPECT_EQ(judge.outcome().end_reason(), "collision");
}

TEST(FlightJudge, PassingBesideRecordsTheClearanceAndReachingTheGoalEndsTheFlight) {
  const world::World w = one_pole_world();
  FlightJudge judge(w, 0.25, 1.0, 100.0);
  for (int i = 0; i <= 190; ++i) {
    const double x = 0.1 * i;
    const bool over = judge.update(0.05 * i, {x, x > 5 && x < 15 ? 1.0 : 0.0, 1.5});
    EXPECT_EQ(over, i == 190) << i;  // x = 19 m: within 1 m of the goal
  }
  const FlightOutcome& o = judge.outcome();
  EXPECT_TRUE(o.success());
  EXPECT_NEAR(o.time_to_goal_s, 9.5, 1e-9);
  EXPECT_NEAR(o.min_clearance_m, 1.0 - 0.05 - 0.25, 1e-9);
  EXPECT_NEAR(o.path_length_m, 18.8 + 2.0 * std::sqrt(0.01 + 1.0), 1e-9);  // two diagonal side steps
}

TEST(FlightJudge, TheTimeLimitAndANonFiniteStateEndTheFlight) {
  const world::World w = one_pole_world();
  FlightJudge slow(w, 0.25, 1.0, 5.0);
  EXPECT_FALSE(slow.update(4.9, {1, 0, 1.5}));
  EXPECT_TRUE(slow.update(5.0, {1.1, 0, 1.5}));
  EXPECT_EQ(slow.outcome().end_reason(), "time limit");
  FlightJudge bad(w, 0.25, 1.0, 5.0);
  EXPECT_TRUE(bad.update(0.0, {std::nan(""), 0, 0}));
  EXPECT_EQ(bad.outcome().end_reason(), "diverged");
}

TEST(FlightJudge, ACollisionNamesTheObstacleHitFirstAlongTheSegment) {
  world::World w = one_pole_world();  // obstacle 0: the pole at x = 10
  w.obstacles.push_back(world::Obstacle::box({5.0, 0.0, 1.5}, {0.2, 2.0, 3.0}));  // 1: a wall at x = 5
  w.obstacles.push_back(world::Obstacle::sphere({5.0, 3.0, 1.5}, 0.5));          // 2: beside the wall
  FlightJudge judge(w, 0.25, 1.0, 100.0);
  EXPECT_FALSE(judge.update(0.0, {1.0, 0.0, 1.5}));
  EXPECT_EQ(judge.outcome().collided_obstacle, -1);
  // One step through the wall and the pole: the wall is met first.
  EXPECT_TRUE(judge.update(0.1, {12.0, 0.0, 1.5}));
  EXPECT_TRUE(judge.outcome().collided);
  EXPECT_EQ(judge.outcome().collided_obstacle, 1);

  // Starting inside an obstacle names it too.
  FlightJudge inside(w, 0.25, 1.0, 100.0);
  EXPECT_TRUE(inside.update(0.0, {5.0, 3.2, 1.5}));
  EXPECT_EQ(inside.outcome().collided_obstacle, 2);

  // From the far side of the wall, along y, into the sphere only.
  FlightJudge side(w, 0.25, 1.0, 100.0);
  EXPECT_FALSE(side.update(0.0, {5.0, 5.0, 1.5}));
  EXPECT_TRUE(side.update(0.1, {5.0, 2.2, 1.5}));
  EXPECT_EQ(side.outcome().collided_obstacle, 2);
}

TEST(FlightJudge, AFlightWithoutCollisionNamesNoObstacle) {
  const world::World w = one_pole_world();
  FlightJudge judge(w, 0.25, 1.0, 5.0);
  EXPECT_FALSE(judge.update(0.0, {0.0, 2.0, 1.5}));
  EXPECT_TRUE(judge.update(6.0, {12.0, 2.0, 1.5}));  // beside the pole, past the time limit
  EXPECT_FALSE(judge.outcome().collided);
  EXPECT_TRUE(judge.outcome().timed_out);
  EXPECT_EQ(judge.outcome().collided_obstacle, -1);
}

TEST(FlightJudgeFailureCause, EveryFailedFlightHasExactlyOneCause) {
  FlightOutcome ok;
  ok.reached = true;
  EXPECT_EQ(failure_cause(ok, false), FailureCause::kNone);
  EXPECT_EQ(failure_cause(ok, true), FailureCause::kNone);  // reached the goal: a camera-video error is no failure

  FlightOutcome hit;
  hit.collided = true;
  hit.collided_obstacle = 3;
  hit.collided_sight = ObstacleSight::kBlocked;
  EXPECT_EQ(failure_cause(hit, false), FailureCause::kCollisionSeen);
  hit.collided_sight = ObstacleSight::kNotBlocked;
  EXPECT_EQ(failure_cause(hit, false), FailureCause::kCollisionUnseen);
  hit.collided_sight = ObstacleSight::kNeverInView;
  EXPECT_EQ(failure_cause(hit, false), FailureCause::kCollisionUnseen);
  hit.collided_sight = ObstacleSight::kUnknown;
  EXPECT_EQ(failure_cause(hit, false), FailureCause::kCollision);
  EXPECT_EQ(failure_cause(hit, true), FailureCause::kError);  // the run failed: not the flight's result
  hit.diverged = true;
  EXPECT_EQ(failure_cause(hit, false), FailureCause::kDiverged);

  FlightOutcome late;
  late.timed_out = true;
  EXPECT_EQ(failure_cause(late, false), FailureCause::kTimeoutMoving);
  late.held_at_end = true;
  EXPECT_EQ(failure_cause(late, false), FailureCause::kTimeoutHolding);
  late.collided = true;  // a collision on the last sample outranks the time limit
  late.collided_sight = ObstacleSight::kBlocked;
  EXPECT_EQ(failure_cause(late, false), FailureCause::kCollisionSeen);

  const FlightOutcome stopped;  // neither goal, collision nor time limit: ended early
  EXPECT_EQ(failure_cause(stopped, false), FailureCause::kError);

  EXPECT_STREQ(to_string(FailureCause::kCollisionSeen), "collision_seen");
  EXPECT_STREQ(to_string(FailureCause::kCollisionUnseen), "collision_unseen");
  EXPECT_STREQ(to_string(FailureCause::kTimeoutHolding), "timeout_holding");
  EXPECT_STREQ(to_string(FailureCause::kTimeoutMoving), "timeout_moving");
  EXPECT_STREQ(to_string(FailureCause::kDiverged), "diverged");
  EXPECT_STREQ(to_string(FailureCause::kError), "error");
}

TEST(FlightJudgeFailureCause, HoldingMeansHoldingOrEscaping) {
  EXPECT_TRUE(holding_for_lack_of_free_region("holding"));
  EXPECT_TRUE(holding_for_lack_of_free_region("escaping"));
  for (const char* mode : {"flying", "waiting", "stale", "failsafe", ""}) {
    EXPECT_FALSE(holding_for_lack_of_free_region(mode)) << mode;
  }
}

}  // namespace
}  // namespace tgboa::demo
