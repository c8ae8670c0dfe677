// The controller flying the model: the paper's experiments (section 3),
// integral action under disturbances, and the integration step.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "control/flight_harness.hpp"
#include "tgboa/bench/alloc_counter.hpp"

namespace tgboa::control {
namespace {

using testing::fly;
using testing::FlightSetup;

plan::ReferencePlan paper_plan(const Eigen::Vector3d& v) { return plan::ReferencePlan::from_vector(v, 5, 5.0); }

void expect_paper_behaviour(const std::string& name, const Eigen::Vector3d& vector_m) {
  const FlightSetup setup;
  const auto result = fly(setup, {paper_plan(vector_m)}, 25.0);
  ASSERT_TRUE(result.finite);
  const TrackingMetrics& m = result.metrics;
  ASSERT_EQ(m.waypoint_count(), 5);
  double worst_settling = 0.0;
  double worst_overshoot = 0.0;
  for (int i = 0; i < m.waypoint_count(); ++i) {
    const auto& w = m.waypoint(i);
    // "at all points, the PI-like controller reaches its stability in 4 s"
    // and holds it until the next point.
    EXPECT_FALSE(std::isnan(w.settling_s)) << name << " waypoint " << i << " never settled";
    EXPECT_LE(w.settling_s, 4.0) << name << " waypoint " << i;
    EXPECT_LT(w.steady_state_error_m, setup.tolerance_m) << name << " waypoint " << i;
    worst_settling = std::max(worst_settling, w.settling_s);
    worst_overshoot = std::max(worst_overshoot, w.overshoot_m);
    std::cout << name << " waypoint " << i + 1 << ": target (" << w.target_m.transpose() << ") settling "
              << w.settling_s << " s, overshoot " << 100.0 * w.overshoot_m << " cm ("
              << (w.step_m > 0 ? 100.0 * w.overshoot_m / w.step_m : 0.0) << " %), steady-state error "
              << 1000.0 * w.steady_state_error_m << " mm\n";
  }
  const double peak_tilt_deg = m.peak_tilt_rad() * 180.0 / 3.141592653589793;
  std::cout << name << ": worst settling " << worst_settling << " s, worst overshoot " << 100.0 * worst_overshoot
            << " cm, peak tilt " << peak_tilt_deg << " deg, RMS error " << m.rms_error_m() << " m, saturation "
            << m.saturation_s() << " s\n";
  ::testing::Test::RecordProperty(name + "_worst_settling_s", std::to_string(worst_settling));
  ::testing::Test::RecordProperty(name + "_worst_overshoot_m", std::to_string(worst_overshoot));
  ::testing::Test::RecordProperty(name + "_peak_tilt_deg", std::to_string(peak_tilt_deg));
  EXPECT_LE(m.peak_tilt_rad(), setup.control.max_tilt_rad + 0.05);
  EXPECT_LT((result.final_state.position_m() - vector_m).norm(), setup.tolerance_m);
}

TEST(PaperExperiments, Experiment1F7ReachesEveryWaypointWithinFourSeconds) {
  expect_paper_behaviour("f7", Eigen::Vector3d(10.0, 2.4, 0.613));
}

TEST(PaperExperiments, Experiment2F1ReachesEveryWaypointWithinFourSeconds) {
  expect_paper_behaviour("f1", Eigen::Vector3d(10.0, 0.0, 0.0));
}

TEST(PaperExperiments, Experiment3F12ReachesEveryWaypointWithinFourSeconds) {
  expect_paper_behaviour("f12", Eigen::Vector3d(10.0, -2.4, -1.838));
}

TEST(PaperExperiments, Figure12ChainStartsEachVectorWhereThePreviousEnded) {
  const FlightSetup setup;
  const Eigen::Vector3d f7(10.0, 2.4, 0.613);
  const Eigen::Vector3d f1(10.0, 0.0, 0.0);
  const Eigen::Vector3d f12(10.0, -2.4, -1.838);
  const auto result = fly(setup, {paper_plan(f7), paper_plan(f1), paper_plan(f12)}, 75.0);
  ASSERT_TRUE(result.finite);
  ASSERT_EQ(result.metrics.waypoint_count(), 15);
  for (int i = 0; i < 15; ++i) EXPECT_LE(result.metrics.waypoint(i).settling_s, 4.0) << "waypoint " << i;
  // The end is the sum of the vectors, up to the settling errors at each switch.
  EXPECT_LT((result.final_state.position_m() - (f7 + f1 + f12)).norm(), 3.0 * setup.tolerance_m);
}

TEST(IntegralAction, RemovesSteadyStateErrorWhenTheMassIsTenPercentOff) {
  FlightSetup setup;
  setup.simulated.mass_kg = 1.1 * setup.vehicle.mass_kg;
  const Eigen::Vector3d target(2.0, -1.0, 0.5);
  const auto result = fly(setup, {plan::ReferencePlan::from_vector(target, 1, 30.0)}, 30.0);
  ASSERT_TRUE(result.finite);
  EXPECT_LT((result.final_state.position_m() - target).norm(), 1e-3);
  EXPECT_LT(result.final_state.velocity_m_s().norm(), 1e-3);
}

TEST(IntegralAction, RemovesSteadyStateErrorUnderAConstantWind) {
  FlightSetup setup;
  setup.wind_force_n = Eigen::Vector3d(1.0, -0.8, 0.3);  // about 10 % of the weight
  const Eigen::Vector3d target(2.0, 1.0, -0.5);
  const auto plans = {plan::ReferencePlan::from_vector(target, 1, 60.0)};
  const auto at_15s = fly(setup, plans, 15.0);
  const auto at_30s = fly(setup, plans, 30.0);
  ASSERT_TRUE(at_30s.finite);
  const double error_15s_m = (at_15s.final_state.position_m() - target).norm();
  const double error_30s_m = (at_30s.final_state.position_m() - target).norm();
  std::cout << "wind: error " << 1000.0 * error_15s_m << " mm at 15 s, " << 1000.0 * error_30s_m << " mm at 30 s\n";
  // Proportional action alone would leave |F| / (m k_1 k_2) = 7 cm; the
  // velocity integrators cancel the force and the slow position integral
  // (pole -0.01/s, by design) bleeds off the rest.
  EXPECT_LT(error_30s_m, 3e-3);
  EXPECT_LT(error_30s_m, error_15s_m);
  // The vehicle leans into the wind: pitch balances the force along x.
  const double mg = setup.vehicle.mass_kg * setup.vehicle.gravity_m_s2;
  EXPECT_NEAR(std::sin(at_30s.final_state.pitch_rad()), -1.0 / (mg - 0.3), 0.01);
}

TEST(IntegralAction, WithoutVelocityIntegratorsTheWindLeavesAnOffset) {
  // The control experiment for the test above.
  FlightSetup setup;
  setup.wind_force_n = Eigen::Vector3d(1.0, -0.8, 0.3);
  setup.control.x2.k0_per_s2 = 1e-9;
  setup.control.y2.k0_per_s2 = 1e-9;
  setup.control.z2.k0_per_s2 = 1e-9;
  const Eigen::Vector3d target(2.0, 1.0, -0.5);
  const auto result = fly(setup, {plan::ReferencePlan::from_vector(target, 1, 30.0)}, 30.0);
  EXPECT_GT((result.final_state.position_m() - target).norm(), 0.02);
}

TEST(IntegralAction, WithoutIntegratorsAMassErrorLeavesAnOffset) {
  // The control: near-zero integral gains leave the altitude short after the
  // same time, so the previous test really exercises the integrators.
  FlightSetup setup;
  setup.simulated.mass_kg = 1.1 * setup.vehicle.mass_kg;
  setup.control.z1.k0_per_s2 = 1e-9;
  setup.control.z2.k0_per_s2 = 1e-9;
  const Eigen::Vector3d target(0.0, 0.0, 1.0);
  const auto result = fly(setup, {plan::ReferencePlan::from_vector(target, 1, 20.0)}, 20.0);
  EXPECT_GT(std::abs(result.final_state.position_m().z() - target.z()), 0.01);
}

TEST(Integration, Rk4AtOneMillisecondAgreesWithATenthOfAMillisecondOverTwentyFiveSeconds) {
  FlightSetup coarse;
  FlightSetup fine = coarse;
  fine.substeps = 10;  // same 1 kHz control, RK4 at 0.1 ms
  const auto plans = {paper_plan(Eigen::Vector3d(10.0, 2.4, 0.613))};
  const auto a = fly(coarse, plans, 25.0, 10);
  const auto b = fly(fine, plans, 25.0, 10);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < a.positions.size(); ++i) worst_m = std::max(worst_m, (a.positions[i] - b.positions[i]).norm());
  std::cout << "max |p(1 ms) - p(0.1 ms)| over 25 s = " << worst_m << " m\n";
  EXPECT_LT(worst_m, 1e-3);
}

TEST(SmoothReference, TracksMinimumJerkMovesWithFeedForward) {
  FlightSetup setup;
  setup.reference.mode = plan::ReferenceMode::kSmooth;
  const auto result = fly(setup, {paper_plan(Eigen::Vector3d(10.0, -2.4, -1.838))}, 25.0);
  ASSERT_TRUE(result.finite);
  // With feed-forward the vehicle stays close to the moving reference.
  EXPECT_LT(result.metrics.rms_error_m(), 0.05);
  for (int i = 0; i < result.metrics.waypoint_count(); ++i) {
    EXPECT_LE(result.metrics.waypoint(i).settling_s, setup.reference.move_s + 0.5) << "waypoint " << i;
  }
  std::cout << "smooth f12: RMS error " << result.metrics.rms_error_m() << " m, peak tilt "
            << result.metrics.peak_tilt_rad() << " rad\n";
}

TEST(FullKinematics, PaperExperimentStillSettlesWithEquationNine) {
  FlightSetup setup;
  setup.simulated.attitude_kinematics = dynamics::AttitudeKinematics::kFull;
  const auto result = fly(setup, {paper_plan(Eigen::Vector3d(10.0, 2.4, 0.613))}, 25.0);
  ASSERT_TRUE(result.finite);
  for (int i = 0; i < result.metrics.waypoint_count(); ++i) EXPECT_LE(result.metrics.waypoint(i).settling_s, 4.0);
}

TEST(ControlStep, ControllerAndModelDoNotAllocate) {
  const dynamics::VehicleParams vehicle;
  dynamics::QuadrotorModel model(vehicle);
  BacksteppingController controller(vehicle, ControllerParams{}, 0.001);
  plan::ReferenceQueue queue(plan::ReferenceParams{});
  queue.start_plan(paper_plan(Eigen::Vector3d(10.0, 2.4, 0.613)), 0.0, {});
  TrackingMetrics metrics(0.05);
  const bench::AllocCounter allocs;
  bool saturated = false;
  for (int i = 0; i < 5000; ++i) {
    const double t = 0.001 * i;
    const auto ref = queue.sample(t);
    const auto out = controller.compute(model.state(), ref, model.relative_rotor_speed_rad_s(), saturated);
    saturated = model.step(out.u, 0.001).saturated;
    metrics.update(t + 0.001, 0.001, model.state().position_m(), model.state().euler_rad(), ref, saturated);
  }
  EXPECT_EQ(allocs.count(), 0u);
  EXPECT_TRUE(model.state().vec.allFinite());
}

TEST(HoldPlan, HoversInPlace) {
  const FlightSetup setup;
  const auto result = fly(setup, {plan::ReferencePlan::hold()}, 5.0);
  EXPECT_LT(result.final_state.position_m().norm(), 1e-6);
}

}  // namespace
}  // namespace tgboa::control
