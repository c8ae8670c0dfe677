#pragma once
// Physical parameters of the quadrotor (paper Table 2, an F-450 frame) and of
// its rotors. The controller is given its own copy, so a test or a profile can
// make the simulated vehicle differ from the one the controller believes in.

#include <array>
#include <cmath>

#include "tgboa/core/params.hpp"

namespace tgboa::dynamics {

// How Euler angles follow the body rates. The paper's model (12) uses the
// small-angle form of (9), Theta_dot = Omega; "full" integrates (9) itself.
enum class AttitudeKinematics { kSmallAngle, kFull };

inline constexpr std::array<core::Choice<AttitudeKinematics>, 2> kAttitudeKinematicsChoices{{
    {"small_angle", AttitudeKinematics::kSmallAngle},
    {"full", AttitudeKinematics::kFull},
}};

struct VehicleParams {
  double mass_kg = 1.3;
  double arm_length_m = 0.233;
  double jx_kg_m2 = 8.825e-3;
  double jy_kg_m2 = 8.825e-3;
  double jz_kg_m2 = 14.39e-3;
  double jr_kg_m2 = 104e-6;
  double gravity_m_s2 = 9.81;
  // b: Table 2 prints no unit; F_i = b w_i^2 makes it N s^2/rad^2.
  double thrust_coeff_n_s2 = 52.5e-6;
  // c: the yaw torque per squared rotor speed, N m s^2/rad^2. Table 2 prints
  // N s^2 rad^-2, a force per squared speed, without the metre; (10) and the
  // text use c only for the drag torque, so it is read as a torque
  // coefficient (docs/paper-notes.md M6, M14).
  double drag_coeff_n_m_s2 = 1.15e-6;
  // Not in the paper. 246 rad/s hovers; 400 rad/s gives a thrust/weight ratio of 2.6.
  double rotor_speed_min_rad_s = 0.0;
  double rotor_speed_max_rad_s = 400.0;
  double motor_time_constant_s = 0.0;
  AttitudeKinematics attitude_kinematics = AttitudeKinematics::kSmallAngle;

  template <class V>
  void visit(V& v) {
    v.real("mass_kg", mass_kg, {0.01, 1000.0}, "kg", "Mass m (Table 2: 1.3)");
    v.real("arm_length_m", arm_length_m, {0.01, 10.0}, "m", "Distance l from the centre of mass to a rotor axis (Table 2: 0.233)");
    v.real("jx_kg_m2", jx_kg_m2, {1e-6, 100.0}, "kg m^2", "Inertia J_x about body x (Table 2: 8.825e-3)");
    v.real("jy_kg_m2", jy_kg_m2, {1e-6, 100.0}, "kg m^2", "Inertia J_y about body y (Table 2: 8.825e-3)");
    v.real("jz_kg_m2", jz_kg_m2, {1e-6, 100.0}, "kg m^2", "Inertia J_z about body z (Table 2: 14.39e-3)");
    v.real("jr_kg_m2", jr_kg_m2, {0.0, 1.0}, "kg m^2", "Rotor inertia J_R about its axis, gyroscopic term (Table 2: 104e-6)");
    v.real("gravity_m_s2", gravity_m_s2, {0.0, 100.0}, "m/s^2", "Gravity g (Table 2: 9.81)");
    v.real("thrust_coeff_n_s2", thrust_coeff_n_s2, {1e-9, 1.0}, "N s^2/rad^2",
           "Thrust coefficient b, F_i = b w_i^2 (Table 2: 52.5e-6)");
    v.real("drag_coeff_n_m_s2", drag_coeff_n_m_s2, {0.0, 1.0}, "N m s^2/rad^2",
           "Drag-torque coefficient c, yaw torque c (-w1^2 + w2^2 - w3^2 + w4^2) (Table 2: 1.15e-6)");
    v.real("rotor_speed_min_rad_s", rotor_speed_min_rad_s, {0.0, 1e5}, "rad/s",
           "Lowest rotor speed the motors give (not in the paper; 0 lets a motor stop)");
    v.real("rotor_speed_max_rad_s", rotor_speed_max_rad_s, {1.0, 1e5}, "rad/s",
           "Highest rotor speed the motors give (not in the paper; 400 gives thrust/weight 2.6)");
    v.real("motor_time_constant_s", motor_time_constant_s, {0.0, 10.0}, "s",
           "First-order motor lag; 0 = off, rotors reach the commanded speed at once (as in the paper)");
    v.choice("attitude_kinematics", attitude_kinematics, kAttitudeKinematicsChoices,
             "Euler-angle kinematics: small_angle (paper (12): Theta_dot = Omega) or full (paper (9))");
  }

  void validate() const {
    if (!(rotor_speed_max_rad_s > rotor_speed_min_rad_s)) {
      throw core::ConfigError("vehicle.rotor_speed_max_rad_s", "must be greater than vehicle.rotor_speed_min_rad_s");
    }
    if (4.0 * thrust_coeff_n_s2 * rotor_speed_max_rad_s * rotor_speed_max_rad_s <= mass_kg * gravity_m_s2) {
      throw core::ConfigError("vehicle.rotor_speed_max_rad_s",
                              "four rotors at this speed cannot lift the vehicle (4 b w_max^2 <= m g)");
    }
    if (4.0 * thrust_coeff_n_s2 * rotor_speed_min_rad_s * rotor_speed_min_rad_s >= mass_kg * gravity_m_s2) {
      throw core::ConfigError("vehicle.rotor_speed_min_rad_s", "the idle thrust alone lifts the vehicle (4 b w_min^2 >= m g)");
    }
  }

  // Rotor speed at which four rotors carry the weight.
  [[nodiscard]] double hover_rotor_speed_rad_s() const noexcept {
    return std::sqrt(mass_kg * gravity_m_s2 / (4.0 * thrust_coeff_n_s2));
  }
};

}  // namespace tgboa::dynamics
