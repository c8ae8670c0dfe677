#pragma once
// One piece of a reference: a quintic polynomial per axis over
// [start_s, start_s + duration_s]. A held point is the quintic with only the
// constant term; a minimum-jerk move is the quintic that meets given
// position, velocity and acceleration at both ends (the unique minimiser of
// the integral of squared jerk with those boundary conditions).

#include <Eigen/Core>

#include "tgboa/control/tracking_reference.hpp"

namespace tgboa::plan {

struct ReferenceSegment {
  // Column a holds axis a's coefficients c0..c5 of sum c_j tau^j, tau = t - start_s.
  Eigen::Matrix<double, 6, 3> coeffs = Eigen::Matrix<double, 6, 3>::Zero();
  double start_s = 0.0;
  double duration_s = 0.0;
  double yaw_rad = 0.0;
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();  // the waypoint this segment belongs to
  int waypoint_index = -1;

  [[nodiscard]] double end_s() const noexcept { return start_s + duration_s; }

  [[nodiscard]] static ReferenceSegment hold(const Eigen::Vector3d& p_m, double start_s, double duration_s) noexcept;

  // Boundary conditions (p0, v0, a0) at start_s and (p1, v1, a1) at
  // start_s + duration_s; duration_s must be positive.
  [[nodiscard]] static ReferenceSegment min_jerk(const Eigen::Vector3d& p0_m, const Eigen::Vector3d& v0_m_s,
                                                 const Eigen::Vector3d& a0_m_s2, const Eigen::Vector3d& p1_m,
                                                 const Eigen::Vector3d& v1_m_s, const Eigen::Vector3d& a1_m_s2,
                                                 double start_s, double duration_s) noexcept;

  // Position, velocity and acceleration at t_s (clamped into the segment).
  [[nodiscard]] control::TrackingReference sample(double t_s) const noexcept;
};

}  // namespace tgboa::plan
