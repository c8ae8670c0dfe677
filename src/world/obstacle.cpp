#include "tgboa/world/obstacle.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::world {

namespace {
// Distance to a 2-D or 3-D axis-aligned slab set, given per-axis signed
// excesses q (positive outside): the usual exact box formula.
template <int N>
double box_distance(const Eigen::Matrix<double, N, 1>& q) noexcept {
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}
}  // namespace

Obstacle Obstacle::box(const Eigen::Vector3d& center_m, const Eigen::Vector3d& size_m) noexcept {
  Obstacle o;
  o.shape = Shape::kBox;
  o.center_m = center_m;
  o.half_extents_m = 0.5 * size_m;
  return o;
}

Obstacle Obstacle::pole(double x_m, double y_m, double radius_m, double height_m) noexcept {
  Obstacle o;
  o.shape = Shape::kPole;
  o.center_m = {x_m, y_m, 0.0};
  o.radius_m = radius_m;
  o.height_m = height_m;
  return o;
}

Obstacle Obstacle::sphere(const Eigen::Vector3d& center_m, double radius_m) noexcept {
  Obstacle o;
  o.shape = Shape::kSphere;
  o.center_m = center_m;
  o.radius_m = radius_m;
  return o;
}

double Obstacle::signed_distance_m(const Eigen::Vector3d& p_world) const noexcept {
  switch (shape) {
    case Shape::kBox:
      return box_distance<3>((p_world - center_m).cwiseAbs() - half_extents_m);
    case Shape::kPole: {
      // A capped cylinder is a box in (radial, vertical) coordinates.
      const double radial_m = std::hypot(p_world.x() - center_m.x(), p_world.y() - center_m.y());
      const double half_h_m = 0.5 * height_m;
      const Eigen::Vector2d q(radial_m - radius_m, std::abs(p_world.z() - half_h_m) - half_h_m);
      return box_distance<2>(q);
    }
    case Shape::kSphere:
      return (p_world - center_m).norm() - radius_m;
  }
  return 0.0;  // unreachable: every enumerator returns above
}

}  // namespace tgboa::world
