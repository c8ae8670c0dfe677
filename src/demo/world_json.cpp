#include "tgboa/demo/world_json.hpp"

#include "json_values.hpp"

namespace tgboa::demo {

namespace {
using detail::vec_json;
}  // namespace

nlohmann::json world_json(const world::World& w) {
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& o : w.obstacles) {
    switch (o.shape) {
      case world::Obstacle::Shape::kBox:
        obstacles.push_back(
            {{"shape", "box"}, {"center", vec_json(o.center_m)}, {"half_extents", vec_json(o.half_extents_m)}});
        break;
      case world::Obstacle::Shape::kPole:
        obstacles.push_back(
            {{"shape", "pole"}, {"center", vec_json(o.center_m)}, {"radius", o.radius_m}, {"height", o.height_m}});
        break;
      case world::Obstacle::Shape::kSphere:
        obstacles.push_back({{"shape", "sphere"}, {"center", vec_json(o.center_m)}, {"radius", o.radius_m}});
        break;
    }
  }
  return {{"name", w.name}, {"start", vec_json(w.start_m)}, {"goal", vec_json(w.goal_m)}, {"obstacles", obstacles}};
}

}  // namespace tgboa::demo
