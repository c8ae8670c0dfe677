#include <algorithm>

#include "tgboa/plan/line_trajectory.hpp"

namespace tgboa::plan {

LineTrajectory make_line_trajectory(int region_id, const Eigen::Vector3d& origin_m, const Eigen::Vector3d& vector_m,
                                    int waypoint_count, double hold_s) noexcept {
  LineTrajectory t;
  t.region_id = region_id;
  t.origin_m = origin_m;
  t.vector_m = vector_m;
  t.waypoint_count = std::clamp(waypoint_count, 1, kMaxWaypoints);
  t.hold_s = hold_s;
  for (int i = 1; i <= t.waypoint_count; ++i) {
    t.waypoints_m[static_cast<std::size_t>(i - 1)] = origin_m + (static_cast<double>(i) / t.waypoint_count) * vector_m;
  }
  return t;
}

}  // namespace tgboa::plan
