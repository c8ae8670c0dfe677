#include "tgboa/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tgboa::world {

double clearance_m(const World& world, const Eigen::Vector3d& p_world) noexcept {
  double best_m = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : world.obstacles) best_m = std::min(best_m, o.signed_distance_m(p_world));
  return best_m;
}

bool collides(const World& world, const Eigen::Vector3d& p_world, double radius_m) noexcept {
  return clearance_m(world, p_world) < radius_m;
}

bool segment_collides(const World& world, const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world,
                      double radius_m) noexcept {
  // Sphere tracing: the clearance is a 1-Lipschitz distance, so no obstacle
  // can come within radius_m of the segment before t + (clearance - radius).
  // The minimum step bounds the work when the segment grazes a surface.
  const Eigen::Vector3d d = b_world - a_world;
  const double length_m = d.norm();
  if (!std::isfinite(length_m) || !std::isfinite(radius_m)) return true;  // cannot vouch for it
  const double min_step_m = std::max(1e-4, 1e-6 * length_m);
  double t_m = 0.0;
  for (;;) {
    const Eigen::Vector3d p = length_m > 0.0 ? Eigen::Vector3d(a_world + d * (t_m / length_m)) : a_world;
    const double c_m = clearance_m(world, p);
    if (c_m < radius_m) return true;
    if (t_m >= length_m) return false;
    t_m = std::min(length_m, t_m + std::max(c_m - radius_m, min_step_m));
  }
}

}  // namespace tgboa::world
