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

}  // namespace
}  // namespace tgboa::demo
