#pragma once
// A world as JSON, for `tgboa demo --out`'s world.json (read by
// tools/plot_world.py): {"name", "start": [x,y,z], "goal": [x,y,z],
// "obstacles": [{"shape": "box", "center", "half_extents"} |
// {"shape": "pole", "center", "radius", "height"} |
// {"shape": "sphere", "center", "radius"}]}, metres, world FLU.
// (world.yaml, the loadable form, is world::world_to_yaml.)

#include <nlohmann/json.hpp>

#include "tgboa/world/world.hpp"

namespace tgboa::demo {

[[nodiscard]] nlohmann::json world_json(const world::World& w);

}  // namespace tgboa::demo
