#include "tgboa/plan/reference_segment.hpp"

#include <algorithm>

namespace tgboa::plan {

ReferenceSegment ReferenceSegment::hold(const Eigen::Vector3d& p_m, double start_s, double duration_s) noexcept {
  ReferenceSegment s;
  s.coeffs.row(0) = p_m.transpose();
  s.start_s = start_s;
  s.duration_s = duration_s;
  s.target_m = p_m;
  return s;
}

ReferenceSegment ReferenceSegment::min_jerk(const Eigen::Vector3d& p0_m, const Eigen::Vector3d& v0_m_s,
                                            const Eigen::Vector3d& a0_m_s2, const Eigen::Vector3d& p1_m,
                                            const Eigen::Vector3d& v1_m_s, const Eigen::Vector3d& a1_m_s2,
                                            double start_s, double duration_s) noexcept {
  ReferenceSegment s;
  s.start_s = start_s;
  s.duration_s = duration_s;
  s.target_m = p1_m;
  const double t1 = duration_s;
  const double t2 = t1 * t1;
  const double t3 = t2 * t1;
  const double t4 = t3 * t1;
  const double t5 = t4 * t1;
  for (int a = 0; a < 3; ++a) {
    const double dp = p1_m[a] - p0_m[a];
    const double v0 = v0_m_s[a];
    const double v1 = v1_m_s[a];
    const double a0 = a0_m_s2[a];
    const double a1 = a1_m_s2[a];
    s.coeffs(0, a) = p0_m[a];
    s.coeffs(1, a) = v0;
    s.coeffs(2, a) = 0.5 * a0;
    s.coeffs(3, a) = (20.0 * dp - (8.0 * v1 + 12.0 * v0) * t1 - (3.0 * a0 - a1) * t2) / (2.0 * t3);
    s.coeffs(4, a) = (-30.0 * dp + (14.0 * v1 + 16.0 * v0) * t1 + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t4);
    s.coeffs(5, a) = (12.0 * dp - 6.0 * (v1 + v0) * t1 - (a0 - a1) * t2) / (2.0 * t5);
  }
  return s;
}

control::TrackingReference ReferenceSegment::sample(double t_s) const noexcept {
  const double tau = std::clamp(t_s - start_s, 0.0, duration_s);
  const auto& c = coeffs;
  control::TrackingReference r;
  // Horner's rule for the polynomial and its first two derivatives.
  r.position_m =
      (((((c.row(5) * tau + c.row(4)) * tau + c.row(3)) * tau + c.row(2)) * tau + c.row(1)) * tau + c.row(0)).transpose();
  r.velocity_m_s =
      ((((5.0 * c.row(5) * tau + 4.0 * c.row(4)) * tau + 3.0 * c.row(3)) * tau + 2.0 * c.row(2)) * tau + c.row(1))
          .transpose();
  r.acceleration_m_s2 =
      (((20.0 * c.row(5) * tau + 12.0 * c.row(4)) * tau + 6.0 * c.row(3)) * tau + 2.0 * c.row(2)).transpose();
  r.yaw_rad = yaw_rad;
  r.target_m = target_m;
  r.waypoint_index = waypoint_index;
  return r;
}

}  // namespace tgboa::plan
