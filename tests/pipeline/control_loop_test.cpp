#include <gtest/gtest.h>

#include "tgboa/pipeline/control_loop.hpp"

namespace tgboa::pipeline {
namespace {

PlanMessage go(int region, const Eigen::Vector3d& v, std::uint64_t seq = 0) {
  PlanMessage m;
  m.seq = seq;
  m.flown_region = region;
  m.plan = plan::ReferencePlan::from_vector(v, 5, 1.0, region);
  return m;
}

PlanMessage hold() {
  PlanMessage m;
  m.flown_region = 0;
  m.plan = plan::ReferencePlan::hold();
  return m;
}

struct Fixture {
  flight::ClosedLoop loop{dynamics::VehicleParams{}, dynamics::SimulationParams{}, control::ControllerParams{},
                          plan::ReferenceParams{}};
  ControlLoop control{loop, 10, nullptr};
  void run_s(double s) {
    const int n = static_cast<int>(s / loop.step_s());
    for (int i = 0; i < n; ++i) control.step();
  }
};

TEST(ControlLoop, StartsATrajectoryOnlyWhenTheFlownRegionChanges) {
  Fixture f;
  EXPECT_EQ(f.control.mode(), FlightMode::kWaiting);
  f.control.apply(go(7, {2, 0.5, 0.1}));
  EXPECT_EQ(f.control.mode(), FlightMode::kFlying);
  EXPECT_EQ(f.control.replans(), 1u);
  f.run_s(1.0);
  f.control.apply(go(7, {2, 0.5, 0.1}));  // same region: keep flying the same trajectory
  EXPECT_EQ(f.control.replans(), 1u);
  f.control.apply(go(1, {2, 0, 0}));  // Figure 12: a new trajectory from here
  EXPECT_EQ(f.control.replans(), 2u);
  EXPECT_EQ(f.control.flown_region(), 1);
}

PlanMessage escape(double climb_m) {
  PlanMessage m = hold();
  m.escape = true;
  m.plan = plan::ReferencePlan::from_vector({0, 0, climb_m}, 1, 1.0, 0);
  return m;
}

TEST(ControlLoop, AnEscapeClimbIsNotInterruptedByHoldsButEndsWhenARegionIsFree) {
  Fixture f;
  f.control.apply(go(1, {2, 0, 0}));
  f.control.apply(hold());
  const double z0 = f.loop.state().position_m().z();
  f.control.apply(escape(1.5));
  EXPECT_EQ(f.control.mode(), FlightMode::kEscaping);
  EXPECT_EQ(f.control.escapes(), 1u);
  for (int i = 0; i < 20; ++i) {
    f.control.apply(hold());  // still nothing free: keep climbing
    f.run_s(0.25);
  }
  EXPECT_EQ(f.control.mode(), FlightMode::kEscaping);
  EXPECT_NEAR(f.loop.state().position_m().z(), z0 + 1.5, 0.05);
  f.control.apply(go(4, {2, 0, 0.5}));
  EXPECT_EQ(f.control.mode(), FlightMode::kFlying);
}

TEST(ControlLoop, HoldFailsafeResumesWhenPlansReturn) {
  Fixture f;
  f.control.apply(go(1, {2, 0, 0}));
  f.control.mark_stale();
  f.control.mark_failsafe(/*land=*/false, 0.5);
  EXPECT_EQ(f.control.mode(), FlightMode::kFailsafe);
  f.control.apply(go(1, {2, 0, 0}));
  EXPECT_EQ(f.control.mode(), FlightMode::kFlying);
}

TEST(ControlLoop, LandFailsafeDescendsToTheGroundAndIgnoresLaterPlans) {
  Fixture f;
  f.control.apply(go(4, {1, 0, 2}));
  f.run_s(6.0);
  ASSERT_GT(f.loop.state().position_m().z(), 1.5);
  const Eigen::Vector3d here = f.loop.state().position_m();
  f.control.mark_failsafe(/*land=*/true, 1.0);
  EXPECT_TRUE(f.control.landed_by_failsafe());
  f.run_s(2.0);
  f.control.apply(go(1, {2, 0, 0}));  // the link is back, but a landed vehicle stays landed
  EXPECT_EQ(f.control.mode(), FlightMode::kFailsafe);
  f.run_s(4.0);
  const Eigen::Vector3d p = f.loop.state().position_m();
  EXPECT_NEAR(p.z(), 0.0, 0.05);
  EXPECT_NEAR(p.x(), here.x(), 0.1);
  EXPECT_NEAR(p.y(), here.y(), 0.1);
}

TEST(ControlLoop, FliesTheReferenceAndHoldsOrGoesStaleOnRequest) {
  Fixture f;
  f.control.apply(go(1, {2, 0, 0}));
  f.run_s(5.5);  // 5 points held 1 s each, then hold the end
  EXPECT_NEAR(f.loop.state().position_m().x(), 2.0, 0.05);
  f.control.apply(hold());
  EXPECT_EQ(f.control.mode(), FlightMode::kHolding);
  const Eigen::Vector3d here = f.loop.state().position_m();
  f.run_s(2.0);
  EXPECT_LT((f.loop.state().position_m() - here).norm(), 0.05);
  f.control.mark_stale();
  EXPECT_EQ(f.control.mode(), FlightMode::kStale);
  f.control.apply(go(1, {2, 0, 0}));  // the link is back: resume from the current position
  EXPECT_EQ(f.control.mode(), FlightMode::kFlying);
  f.run_s(5.5);
  EXPECT_NEAR(f.loop.state().position_m().x(), 4.0, 0.05);
}

TEST(ControlLoop, RestartsTheSameRegionAfterTheTrajectoryIsFlown) {
  Fixture f;
  f.control.apply(go(1, {2, 0, 0}));
  f.run_s(5.2);
  f.control.apply(go(1, {2, 0, 0}));
  EXPECT_EQ(f.control.replans(), 2u);
}

}  // namespace
}  // namespace tgboa::pipeline
