#pragma once
// Gains and limits of the PI-like backstepping controller (paper 2.4.2-2.4.5).
// The paper gives no numbers. The defaults place the two real poles of every
// stage (A of (21) and (50) has poles -a, -b: k = a + b, k0 = a b): the fast
// pole sets the stage's bandwidth, each inner stage being about four times
// faster than the attitude/rate stage it serves (1.7x for velocity over
// position), and the slow pole is the integral action. docs/controller.md
// explains the choice.
//
//   stage                 poles (1/s)        k       k0
//   z1 altitude             -2.9, -0.01      2.91    0.029
//   z2 climb rate           -8,   -1         9       8
//   x1, y1 position         -2.3, -0.01      2.31    0.023
//   x2, y2 velocity         -4,   -0.5       4.5     2
//   theta1, phi1 sin(angle) -16,  -1         17      16
//   theta2, phi2 rate       -60,  -2         62      120
//   psi1 yaw                -3,   -0.1       3.1     0.3
//   psi2 yaw rate           -12,  -0.5       12.5    6
//
// The position integrators are nearly inert on purpose: a constant
// disturbance is an acceleration bias, which the velocity integrators
// (x2, y2, z2) already cancel with zero position error; a faster position
// integral only adds overshoot to the paper's 2 m steps.

#include "tgboa/control/pi_gains.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::control {

struct ControllerParams {
  PiGains z1{2.91, 0.029};
  PiGains z2{9.0, 8.0};
  PiGains x1{2.31, 0.023};
  PiGains x2{4.5, 2.0};
  PiGains theta1{17.0, 16.0};
  PiGains theta2{62.0, 120.0};
  PiGains y1{2.31, 0.023};
  PiGains y2{4.5, 2.0};
  PiGains phi1{17.0, 16.0};
  PiGains phi2{62.0, 120.0};
  PiGains psi1{3.1, 0.3};
  PiGains psi2{12.5, 6.0};

  double max_tilt_rad = 0.35;
  double max_angular_rate_rad_s = 3.0;
  double max_horizontal_speed_m_s = 2.5;
  double max_vertical_speed_m_s = 1.5;
  double min_thrust_ratio = 0.2;
  double max_thrust_ratio = 2.0;
  double min_cosine = 0.5;
  double derivative_filter_s = 0.005;
  double integral_band_m = 0.05;
  double integral_band_m_s = 0.1;

  template <class V>
  void visit(V& v) {
    v.section("z1", z1, "Altitude position stage (17): z_2d = z_ref_dot - k e_z1 - k0 Ie_z1; poles -2.9, -0.01");
    v.section("z2", z2, "Altitude velocity stage (20), gives u1; poles -8, -1");
    v.section("x1", x1, "Longitudinal position stage (24): x_2d; poles -2.3, -0.01");
    v.section("x2", x2, "Longitudinal velocity stage (27): gives sin(theta_d); poles -4, -0.5");
    v.section("theta1", theta1, "Pitch stage (29) on e = sin(theta) - sin(theta_d): gives theta_2d; poles -16, -1");
    v.section("theta2", theta2, "Pitch-rate stage (32): gives u3; poles -60, -2");
    v.section("y1", y1, "Lateral position stage (35): y_2d; poles -2.3, -0.01");
    v.section("y2", y2, "Lateral velocity stage (38): gives sin(phi_d); poles -4, -0.5");
    v.section("phi1", phi1, "Roll stage (40) on e = sin(phi) - sin(phi_d): gives phi_2d; poles -16, -1");
    v.section("phi2", phi2, "Roll-rate stage (43): gives u2; poles -60, -2");
    v.section("psi1", psi1, "Yaw stage (46): psi_2d; poles -3, -0.1");
    v.section("psi2", psi2, "Yaw-rate stage (49): gives u4; poles -12, -0.5");
    v.real("max_tilt_rad", max_tilt_rad, {0.01, 1.2}, "rad",
           "Limit on the commanded roll and pitch (|sin(angle_d)| <= sin(limit)); not in the paper");
    v.real("max_angular_rate_rad_s", max_angular_rate_rad_s, {0.01, 100.0}, "rad/s",
           "Limit on the commanded roll and pitch rates theta_2d, phi_2d");
    v.real("max_horizontal_speed_m_s", max_horizontal_speed_m_s, {0.01, 100.0}, "m/s",
           "Limit on the norm of the commanded horizontal velocity (x_2d, y_2d)");
    v.real("max_vertical_speed_m_s", max_vertical_speed_m_s, {0.01, 100.0}, "m/s",
           "Limit on the commanded climb/descent rate z_2d");
    v.real("min_thrust_ratio", min_thrust_ratio, {0.01, 1.0}, "x m g",
           "Lower thrust limit on u1, as a fraction of the weight (keeps (27) and (38) away from u1 = 0)");
    v.real("max_thrust_ratio", max_thrust_ratio, {1.0, 10.0}, "x m g", "Upper thrust limit on u1, as a multiple of the weight");
    v.real("min_cosine", min_cosine, {0.05, 1.0}, "",
           "Smallest |cos| the controller divides by in (20), (27), (29), (38), (40); larger ones pass unchanged");
    v.real("derivative_filter_s", derivative_filter_s, {1e-4, 1.0}, "s",
           "Time constant of the filtered derivatives of sin(theta_d), theta_2d, sin(phi_d), phi_2d, which the paper "
           "uses but does not give in closed form");
    v.real("integral_band_m", integral_band_m, {0.0, 1e6}, "m",
           "Position integrators (Ie_x1, Ie_y1, Ie_z1) integrate e clipped to +/- this, so the paper's 2 m steps "
           "barely charge them while any persistent error still does; inf = plain integral as in the paper");
    v.real("integral_band_m_s", integral_band_m_s, {0.0, 1e6}, "m/s",
           "Velocity integrators (Ie_x2, Ie_y2, Ie_z2) integrate e clipped to +/- this; inf = plain integral");
  }

  void validate() const;
};

}  // namespace tgboa::control
