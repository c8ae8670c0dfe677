#pragma once
// One solid of the simulated world, in the world frame (FLU, z = 0 is the
// ground). Three shapes cover what the camera needs to see and the collision
// check needs to measure: axis-aligned boxes (walls, crates), vertical poles
// standing on the ground (trees, posts) and spheres (anything floating).
// Plain data; signed_distance_m is exact for every shape, so it is also a
// valid bound for sphere tracing (world.hpp).

#include <Eigen/Core>

namespace tgboa::world {

struct Obstacle {
  enum class Shape { kBox, kPole, kSphere };

  Shape shape = Shape::kBox;
  // Box and sphere: the centre. Pole: x, y of the axis; z is ignored (a pole
  // always stands on the ground and reaches height_m).
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  // box only; axis-aligned
  double radius_m = 0.0;                                     // pole and sphere
  double height_m = 0.0;                                     // pole only: from z = 0 up to height_m

  [[nodiscard]] static Obstacle box(const Eigen::Vector3d& center_m, const Eigen::Vector3d& size_m) noexcept;
  [[nodiscard]] static Obstacle pole(double x_m, double y_m, double radius_m, double height_m) noexcept;
  [[nodiscard]] static Obstacle sphere(const Eigen::Vector3d& center_m, double radius_m) noexcept;

  // Euclidean distance from p_world to the surface; negative inside (minus the
  // distance to the nearest surface point).
  [[nodiscard]] double signed_distance_m(const Eigen::Vector3d& p_world) const noexcept;
};

}  // namespace tgboa::world
