#pragma once
// The one place where MAVLink's frames meet the pipeline's.
//
// MAVLink (both autopilots): local world frame NED (x north, y east, z down)
// from the EKF origin; body frame FRD (x forward, y right, z down); Euler
// angles roll, pitch, yaw of FRD relative to NED, Z-Y-X (yaw about down,
// positive clockwise seen from above).
//
// The pipeline: world FLU (x, y, z up) and body FLU (x forward, y left, z
// up); Euler angles Z-Y-X of body FLU relative to world FLU (yaw positive
// counter-clockwise seen from above). tgboa's world x axis is north.
//
// Both pairs differ by the same half turn about x, T = diag(1, -1, -1), so
//   p_flu = T p_ned,  v_flu = T v_ned,  v_body_flu = T v_body_frd,
//   R_flu = T R_ned T, which is (roll, -pitch, -yaw) for Z-Y-X Euler angles.
// T is its own inverse: every conversion here works in both directions.
//
// Pure functions; any thread.
#include <Eigen/Core>
#include <algorithm>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace tgboa::autopilot {

// Local NED <-> world FLU (positions, velocities, accelerations alike).
[[nodiscard]] inline Eigen::Vector3d ned_to_flu(const Eigen::Vector3d& ned) noexcept {
  return {ned.x(), -ned.y(), -ned.z()};
}
[[nodiscard]] inline Eigen::Vector3d flu_to_ned(const Eigen::Vector3d& flu) noexcept {
  return {flu.x(), -flu.y(), -flu.z()};
}
// Body FRD <-> body FLU: the same half turn.
[[nodiscard]] inline Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& frd) noexcept { return ned_to_flu(frd); }
[[nodiscard]] inline Eigen::Vector3d flu_to_frd(const Eigen::Vector3d& flu) noexcept { return flu_to_ned(flu); }

// Euler angles (roll, pitch, yaw), FRD in NED <-> FLU in world FLU.
[[nodiscard]] inline Eigen::Vector3d euler_ned_to_flu(const Eigen::Vector3d& rpy_ned) noexcept {
  return {rpy_ned.x(), -rpy_ned.y(), -rpy_ned.z()};
}
[[nodiscard]] inline Eigen::Vector3d euler_flu_to_ned(const Eigen::Vector3d& rpy_flu) noexcept {
  return euler_ned_to_flu(rpy_flu);
}

// Z-Y-X Euler angles (roll, pitch, yaw) <-> the rotation of the body in the world.
[[nodiscard]] inline Eigen::Quaterniond quaternion_from_euler(const Eigen::Vector3d& rpy) noexcept {
  return Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
}
[[nodiscard]] inline Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q_in) noexcept {
  const Eigen::Quaterniond q = q_in.normalized();
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double sin_pitch = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double pitch = std::asin(sin_pitch);
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, pitch, yaw};
}

// MAVLink's quaternion order is w, x, y, z.
[[nodiscard]] inline std::array<float, 4> to_mavlink_quaternion(const Eigen::Quaterniond& q) noexcept {
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}
[[nodiscard]] inline Eigen::Quaterniond from_mavlink_quaternion(const std::array<float, 4>& q) noexcept {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

// Wraps an angle to (-pi, pi].
[[nodiscard]] inline double wrap_pi(double a_rad) noexcept {
  const double two_pi = 2.0 * M_PI;
  a_rad = std::fmod(a_rad + M_PI, two_pi);
  if (a_rad < 0) a_rad += two_pi;
  return a_rad - M_PI;
}

}  // namespace tgboa::autopilot
