// flight::fly_for / fly_plans: step counts, times, stopping, plan starts,
// divergence.

#include "tgboa/flight/fly.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace tgboa::flight {
namespace {

ClosedLoop make_loop() {
  return ClosedLoop(dynamics::VehicleParams{}, dynamics::SimulationParams{}, control::ControllerParams{},
                    plan::ReferenceParams{});
}

TEST(StepsFor, RoundsUpButIgnoresRoundingError) {
  EXPECT_EQ(steps_for(2.0, 0.001), 2000);
  EXPECT_EQ(steps_for(0.0015, 0.001), 2);
  EXPECT_EQ(steps_for(25.0, 0.001), 25000);
}

TEST(FlyFor, CallsOnStepOncePerStepWithConsecutiveTimes) {
  ClosedLoop loop = make_loop();
  std::vector<double> t;
  long long last_index = -1;
  const Flown f = fly_for(loop, 50, [&](const Step& s) {
    EXPECT_EQ(s.index, last_index + 1);
    last_index = s.index;
    EXPECT_DOUBLE_EQ(s.end_s(), s.t_s + loop.step_s());
    EXPECT_TRUE(s.finite());
    EXPECT_EQ(s.plan_started, -1);
    t.push_back(s.t_s);
    return true;
  });
  EXPECT_EQ(f.steps, 50);
  EXPECT_EQ(f.end, FlyEnd::kSteps);
  ASSERT_EQ(t.size(), 50u);
  EXPECT_DOUBLE_EQ(t.front(), 0.0);
  EXPECT_DOUBLE_EQ(loop.time_s(), 50 * loop.step_s());
}

// Nothing but loop.step() in between: replacing a hand-written loop by
// fly_for changes no result, bit for bit.
TEST(FlyFor, IsTheSameAsSteppingByHand) {
  ClosedLoop by_hand = make_loop();
  ClosedLoop flown = make_loop();
  const plan::ReferencePlan p = plan::ReferencePlan::from_vector({3.0, 1.0, -0.5}, 2, 1.0);
  by_hand.start_plan(p);
  flown.start_plan(p);
  for (int i = 0; i < 1500; ++i) (void)by_hand.step();
  (void)fly_for(flown, 1500, [](const Step&) {});
  EXPECT_EQ(by_hand.time_s(), flown.time_s());
  for (int i = 0; i < by_hand.state().vec.size(); ++i) EXPECT_EQ(by_hand.state().vec[i], flown.state().vec[i]) << i;
}

TEST(FlyFor, StopsAfterTheStepOnStepRefuses) {
  ClosedLoop loop = make_loop();
  int calls = 0;
  const Flown f = fly_for(loop, 1000, [&](const Step&) { return ++calls < 7; });
  EXPECT_EQ(calls, 7);
  EXPECT_EQ(f.steps, 7);
  EXPECT_EQ(f.end, FlyEnd::kStopped);
}

TEST(FlyFor, AcceptsAnObserverReturningNothing) {
  ClosedLoop loop = make_loop();
  int calls = 0;
  const Flown f = fly_for(loop, 12, [&](const Step&) { ++calls; });
  EXPECT_EQ(calls, 12);
  EXPECT_EQ(f.end, FlyEnd::kSteps);
}

TEST(FlyPlans, StartsEachPlanWhenThePreviousEnds) {
  ClosedLoop loop = make_loop();
  const std::vector<plan::ReferencePlan> plans = {plan::ReferencePlan::from_vector({1.0, 0.0, 0.0}, 1, 0.5),
                                                  plan::ReferencePlan::from_vector({0.0, 1.0, 0.0}, 2, 0.25)};
  std::vector<std::pair<int, double>> starts;
  const Flown f = fly_plans(loop, plans, steps_for(1.5, loop.step_s()), [&](const Step& s) {
    if (s.plan_started >= 0) starts.emplace_back(s.plan_started, s.t_s);
  });
  EXPECT_EQ(f.end, FlyEnd::kSteps);
  ASSERT_EQ(starts.size(), 2u);
  EXPECT_EQ(starts[0].first, 0);
  EXPECT_DOUBLE_EQ(starts[0].second, 0.0);
  EXPECT_EQ(starts[1].first, 1);
  EXPECT_NEAR(starts[1].second, 0.5, 1e-9);
}

TEST(FlyPlans, ADivergedStepIsObservedAndEndsTheFlight) {
  ClosedLoop loop = make_loop();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<plan::ReferencePlan> plans = {plan::ReferencePlan::from_vector({nan, 0.0, 0.0}, 1, 1.0)};
  bool saw_non_finite = false;
  int after = 0;
  const Flown f = fly_plans(loop, plans, 100, [&](const Step& s) {
    if (saw_non_finite) ++after;
    if (!s.finite()) saw_non_finite = true;
  });
  EXPECT_EQ(f.end, FlyEnd::kDiverged);
  EXPECT_TRUE(saw_non_finite);
  EXPECT_EQ(after, 0);
  EXPECT_LT(f.steps, 100);
  EXPECT_DOUBLE_EQ(f.diverged_at_s, static_cast<double>(f.steps - 1) * loop.step_s());
}

}  // namespace
}  // namespace tgboa::flight
