#pragma once
// What the controller tracks at one instant: X_ref = (x, y, z, psi) of
// section 2.4 with the first and second derivatives the backstepping laws
// (17), (18), (24), (25), (35), (36), (46), (47) use. Produced by
// plan::ReferenceQueue; a value type, cheap to copy between threads.

#include <Eigen/Core>

namespace tgboa::control {

struct TrackingReference {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();          // world FLU
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();        // feed-forward (smooth mode)
  Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();   // feed-forward (smooth mode)
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double yaw_accel_rad_s2 = 0.0;
  // The waypoint the current segment leads to, and its running number (-1:
  // hovering with no plan). Used by metrics, not by the control law.
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  int waypoint_index = -1;
};

}  // namespace tgboa::control
