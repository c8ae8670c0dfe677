// The Newton-Euler model on its own: equilibria, closed forms, integration.

#include "tgboa/dynamics/quadrotor_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tgboa/dynamics/rotor_mixer.hpp"

namespace tgboa::dynamics {
namespace {

constexpr double kStep = 0.001;

TEST(QuadrotorModel, HoversInPlaceWhenThrustEqualsWeight) {
  const VehicleParams p;
  QuadrotorModel model(p);
  model.reset(State{});
  const Eigen::Vector4d u(p.mass_kg * p.gravity_m_s2, 0.0, 0.0, 0.0);
  for (int i = 0; i < 10000; ++i) {
    const auto status = model.step(u, kStep);
    ASSERT_TRUE(status.finite);
    ASSERT_FALSE(status.saturated);
  }
  EXPECT_LT(model.state().position_m().norm(), 1e-6);
  EXPECT_LT(model.state().euler_rad().norm(), 1e-9);
  EXPECT_NEAR(model.rotor_speeds_rad_s()[0], p.hover_rotor_speed_rad_s(), 1e-9);
}

TEST(QuadrotorModel, FreeFallMatchesClosedFormWhenRotorsAreOff) {
  const VehicleParams p;  // rotor_speed_min 0: zero thrust is reachable
  QuadrotorModel model(p);
  State s0;
  s0.vec.segment<3>(State::kVelocity) = Eigen::Vector3d(1.0, -0.5, 2.0);
  model.reset(s0);
  for (int i = 0; i < 2000; ++i) ASSERT_TRUE(model.step(Eigen::Vector4d::Zero(), kStep).finite);
  const double t = 2.0;
  const Eigen::Vector3d expected(1.0 * t, -0.5 * t, 2.0 * t - 0.5 * p.gravity_m_s2 * t * t);
  EXPECT_LT((model.state().position_m() - expected).norm(), 1e-9);
  EXPECT_NEAR(model.state().velocity_m_s().z(), 2.0 - p.gravity_m_s2 * t, 1e-9);
}

TEST(QuadrotorModel, PureYawTorqueSpinsOnlyYaw) {
  const VehicleParams p;
  QuadrotorModel model(p);
  model.reset(State{});
  const double torque_n_m = 0.02;
  const Eigen::Vector4d u(p.mass_kg * p.gravity_m_s2, 0.0, 0.0, torque_n_m);
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(model.step(u, kStep).finite);
  const double t = 1.0;
  const State& s = model.state();
  EXPECT_NEAR(s.rates_rad_s().z(), torque_n_m / p.jz_kg_m2 * t, 1e-9);
  EXPECT_NEAR(s.yaw_rad(), 0.5 * torque_n_m / p.jz_kg_m2 * t * t, 1e-9);
  EXPECT_EQ(s.roll_rad(), 0.0);
  EXPECT_EQ(s.pitch_rad(), 0.0);
  EXPECT_EQ(s.rates_rad_s().x(), 0.0);
  EXPECT_EQ(s.rates_rad_s().y(), 0.0);
  EXPECT_LT(s.position_m().norm(), 1e-9);
  // The yaw torque comes from unequal rotor speeds: w_R is not zero.
  EXPECT_GT(std::abs(model.relative_rotor_speed_rad_s()), 1.0);
}

TEST(QuadrotorModel, RollAndPitchTorquesTurnTheRightAxes) {
  const VehicleParams p;
  QuadrotorModel model(p);
  model.reset(State{});
  // u2 > 0 rolls positive (left side up), then thrust accelerates towards -y.
  const double mg = p.mass_kg * p.gravity_m_s2;
  for (int i = 0; i < 100; ++i) model.step(Eigen::Vector4d(mg, 0.05, 0.0, 0.0), kStep);
  EXPECT_GT(model.state().roll_rad(), 0.0);
  // Only the gyroscopic term leaks into pitch (w4 != w2 makes w_R != 0).
  EXPECT_NEAR(model.state().pitch_rad(), 0.0, 1e-6);
  for (int i = 0; i < 200; ++i) model.step(Eigen::Vector4d(mg, 0.0, 0.0, 0.0), kStep);
  EXPECT_LT(model.state().velocity_m_s().y(), 0.0);
  // u3 > 0 pitches positive (nose down in FLU), then thrust accelerates towards +x.
  model.reset(State{});
  for (int i = 0; i < 100; ++i) model.step(Eigen::Vector4d(mg, 0.0, 0.05, 0.0), kStep);
  EXPECT_GT(model.state().pitch_rad(), 0.0);
  for (int i = 0; i < 200; ++i) model.step(Eigen::Vector4d(mg, 0.0, 0.0, 0.0), kStep);
  EXPECT_GT(model.state().velocity_m_s().x(), 0.0);
}

TEST(QuadrotorModel, GyroscopicTermCouplesRollRateIntoPitch) {
  // J_R w_R: with unequal rotor pairs spinning and a roll rate, pitch
  // accelerates by +(J_R/J_y) p w_R, the sign of (12).
  const VehicleParams p;
  QuadrotorModel model(p);
  State s;
  s.vec[State::kRates + 0] = 1.0;
  const Eigen::Vector4d speeds(300.0, 200.0, 300.0, 200.0);
  const StateVector dx = model.derivative(s.vec, speeds);
  EXPECT_NEAR(dx[State::kRates + 1], p.jr_kg_m2 * 1.0 * 200.0 / p.jy_kg_m2, 1e-12);
  EXPECT_NEAR(dx[State::kRates + 0], 0.0, 1e-12);
}

TEST(QuadrotorModel, FullKinematicsAgreesWithSmallAngleAtZeroAttitude) {
  VehicleParams full;
  full.attitude_kinematics = AttitudeKinematics::kFull;
  const QuadrotorModel a{VehicleParams{}};
  const QuadrotorModel b{full};
  State s;
  s.vec.segment<3>(State::kRates) = Eigen::Vector3d(0.1, -0.2, 0.3);
  const Eigen::Vector4d w = Eigen::Vector4d::Constant(250.0);
  EXPECT_LT((a.derivative(s.vec, w) - b.derivative(s.vec, w)).norm(), 1e-12);
  // Tilted, (9) differs: yaw rate feeds roll through tan(theta).
  s.vec[State::kEuler + 1] = 0.3;
  EXPECT_GT((a.derivative(s.vec, w) - b.derivative(s.vec, w)).norm(), 1e-3);
}

TEST(QuadrotorModel, NonFiniteStateIsRejectedAndLatched) {
  const VehicleParams p;
  QuadrotorModel model(p);
  model.reset(State{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto bad = model.step(Eigen::Vector4d(nan, 0.0, 0.0, 0.0), kStep);
  EXPECT_FALSE(bad.finite);
  EXPECT_TRUE(model.diverged());
  EXPECT_TRUE(model.state().vec.allFinite());
  const auto after = model.step(Eigen::Vector4d(p.mass_kg * p.gravity_m_s2, 0.0, 0.0, 0.0), kStep);
  EXPECT_FALSE(after.finite);
  model.reset(State{});
  EXPECT_FALSE(model.diverged());
}

TEST(QuadrotorModel, BlowUpInsideTheIntegratorIsDetected) {
  // A state at gimbal lock with full kinematics divides by cos(theta) = 0.
  VehicleParams p;
  p.attitude_kinematics = AttitudeKinematics::kFull;
  QuadrotorModel model(p);
  State s;
  s.vec[State::kEuler + 1] = std::numbers::pi / 2.0;
  s.vec[State::kRates + 2] = std::numeric_limits<double>::infinity();
  model.reset(s);
  EXPECT_FALSE(model.step(Eigen::Vector4d(p.mass_kg * p.gravity_m_s2, 0.0, 0.0, 0.0), kStep).finite);
  EXPECT_TRUE(model.diverged());
}

TEST(QuadrotorModel, MotorLagApproachesTheCommandedSpeedExponentially) {
  VehicleParams p;
  p.motor_time_constant_s = 0.05;
  QuadrotorModel model(p);
  model.reset(State{});
  const double w0 = p.hover_rotor_speed_rad_s();
  const double w1 = 300.0;
  const double thrust = 4.0 * p.thrust_coeff_n_s2 * w1 * w1;
  for (int i = 0; i < 50; ++i) model.step(Eigen::Vector4d(thrust, 0.0, 0.0, 0.0), kStep);
  const double expected = w1 + (w0 - w1) * std::exp(-0.05 / 0.05);
  EXPECT_NEAR(model.rotor_speeds_rad_s()[0], expected, 1e-9);
}

TEST(RotorMixer, InvertsTheMixingOfEquationTen) {
  const VehicleParams p;
  const RotorMixer mixer(p);
  const Eigen::Vector4d u(14.0, 0.3, -0.2, 0.01);
  const auto mixed = mixer.speeds_for(u);
  EXPECT_FALSE(mixed.saturated);
  EXPECT_LT((mixer.inputs_for(mixed.speeds_rad_s) - u).norm(), 1e-9);
}

TEST(RotorMixer, SaysSoWhenTheMotorsCannotGiveTheRequest) {
  const VehicleParams p;
  const RotorMixer mixer(p);
  const auto high = mixer.speeds_for(Eigen::Vector4d(100.0, 0.0, 0.0, 0.0));
  EXPECT_TRUE(high.saturated);
  EXPECT_DOUBLE_EQ(high.speeds_rad_s.maxCoeff(), p.rotor_speed_max_rad_s);
  const auto negative = mixer.speeds_for(Eigen::Vector4d(1.0, 5.0, 0.0, 0.0));
  EXPECT_TRUE(negative.saturated);
  EXPECT_DOUBLE_EQ(negative.speeds_rad_s.minCoeff(), p.rotor_speed_min_rad_s);
  EXPECT_FALSE(mixer.speeds_for(Eigen::Vector4d::Zero()).saturated);
}

TEST(VehicleParams, RejectsRotorsThatCannotLiftTheVehicle) {
  VehicleParams p;
  p.rotor_speed_max_rad_s = 100.0;
  EXPECT_THROW(p.validate(), core::ConfigError);
  VehicleParams ok;
  EXPECT_NO_THROW(ok.validate());
}

}  // namespace
}  // namespace tgboa::dynamics
