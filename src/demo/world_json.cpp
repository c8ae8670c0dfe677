#include "tgboa/demo/world_json.hpp"

namespace tgboa::demo {

namespace {
nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
}  // namespace

nlohmann::json world_json(const world::World& w) {
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& o : w.obstacles) {
    switch (o.shape) {
      case world::Obstacle::Shape::kBox:
        obstacles.push_back({{"shape", "box"}, {"center", vec(o.center_m)}, {"half_extents", vec(o.half_extents_m)}});
        break;
      case world::Obstacle::Shape::kPole:
        obstacles.push_back(
            {{"shape", "pole"}, {"center", vec(o.center_m)}, {"radius", o.radius_m}, {"height", o.height_m}});
        break;
      case world::Obstacle::Shape::kSphere:
        obstacles.push_back({{"shape", "sphere"}, {"center", vec(o.center_m)}, {"radius", o.radius_m}});
        break;
    }
  }
  return {{"name", w.name}, {"start", vec(w.start_m)}, {"goal", vec(w.goal_m)}, {"obstacles", obstacles}};
}

}  // namespace tgboa::demo
