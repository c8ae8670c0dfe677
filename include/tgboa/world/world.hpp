#pragma once
// The simulated world of a closed-loop flight: where the drone starts (f_A),
// where it must go (f_B) and the obstacles in between, all in the world frame
// (FLU, z = 0 is the ground). The ground itself is not an obstacle here: the
// queries below measure only against the solids, so a flight that touches
// the ground has to be judged by its caller.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tgboa/world/obstacle.hpp"

namespace tgboa::world {

struct World {
  std::string name;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  std::vector<Obstacle> obstacles;
};

// Smallest signed distance from p_world to any obstacle surface (negative
// inside one); +infinity when there are no obstacles.
[[nodiscard]] double clearance_m(const World& world, const Eigen::Vector3d& p_world) noexcept;

// True when a sphere of radius_m at p_world touches or enters an obstacle
// (clearance < radius_m).
[[nodiscard]] bool collides(const World& world, const Eigen::Vector3d& p_world, double radius_m) noexcept;

// True when a sphere of radius_m swept along the segment a_world -> b_world
// comes closer than radius_m to an obstacle. Sphere tracing over the exact
// distance, so nothing thin is stepped over; grazes closer than max(0.1 mm, 1e-6 x length) to the
// radius may go either way.
[[nodiscard]] bool segment_collides(const World& world, const Eigen::Vector3d& a_world,
                                    const Eigen::Vector3d& b_world, double radius_m) noexcept;

}  // namespace tgboa::world
