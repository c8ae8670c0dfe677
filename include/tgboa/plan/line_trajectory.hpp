#pragma once
// The straight trajectory of paper eq. 2-5, f_k = P_c + t v_k, and its
// discretisation into the controller's reference: n points P_c + (i/n) v_k,
// i = 1..n, each held hold_s (section 3.1: n = 5, 5 s, 25 s in all).
// A plain value with fixed capacity, so plans pass between threads by copy.

#include <Eigen/Core>
#include <array>

#include "tgboa/plan/plan_params.hpp"

namespace tgboa::plan {

struct LineTrajectory {
  int region_id = 0;  // R_k, 1-based
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // P_c
  Eigen::Vector3d vector_m = Eigen::Vector3d::Zero();  // v_k = P_c C_k
  int waypoint_count = 0;
  std::array<Eigen::Vector3d, kMaxWaypoints> waypoints_m{};
  double hold_s = 0.0;

  // Point at parameter t (t = 1 is the region centre C_k).
  [[nodiscard]] Eigen::Vector3d at(double t) const noexcept { return origin_m + t * vector_m; }
  [[nodiscard]] double duration_s() const noexcept { return waypoint_count * hold_s; }
};

[[nodiscard]] LineTrajectory make_line_trajectory(int region_id, const Eigen::Vector3d& origin_m,
                                                  const Eigen::Vector3d& vector_m, int waypoint_count,
                                                  double hold_s) noexcept;

}  // namespace tgboa::plan
