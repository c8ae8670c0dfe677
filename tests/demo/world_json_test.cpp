// demo::world_json: the world.json that tools/plot_world.py reads.

#include "tgboa/demo/world_json.hpp"

#include <gtest/gtest.h>

namespace tgboa::demo {
namespace {

TEST(WorldJson, HasEveryObstacleWithItsShape) {
  world::World w;
  w.name = "three";
  w.start_m = {0.0, 0.0, 1.5};
  w.goal_m = {40.0, 1.0, 1.5};
  w.obstacles.push_back(world::Obstacle::box({10.0, 0.0, 1.0}, {2.0, 4.0, 2.0}));
  w.obstacles.push_back(world::Obstacle::pole(20.0, -1.0, 0.3, 6.0));
  w.obstacles.push_back(world::Obstacle::sphere({30.0, 2.0, 2.0}, 0.8));
  const nlohmann::json j = world_json(w);
  EXPECT_EQ(j["name"], "three");
  EXPECT_EQ(j["start"], nlohmann::json::array({0.0, 0.0, 1.5}));
  EXPECT_EQ(j["goal"], nlohmann::json::array({40.0, 1.0, 1.5}));
  ASSERT_EQ(j["obstacles"].size(), 3u);
  const auto& box = j["obstacles"][0];
  EXPECT_EQ(box["shape"], "box");
  EXPECT_EQ(box["center"], nlohmann::json::array({10.0, 0.0, 1.0}));
  EXPECT_EQ(box["half_extents"], nlohmann::json::array({1.0, 2.0, 1.0}));
  const auto& pole = j["obstacles"][1];
  EXPECT_EQ(pole["shape"], "pole");
  EXPECT_DOUBLE_EQ(pole["radius"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(pole["height"].get<double>(), 6.0);
  EXPECT_EQ(j["obstacles"][2]["shape"], "sphere");
  EXPECT_DOUBLE_EQ(j["obstacles"][2]["radius"].get<double>(), 0.8);
}

TEST(WorldJson, AnEmptyWorldHasAnEmptyObstacleList) {
  const nlohmann::json j = world_json(world::World{});
  ASSERT_TRUE(j["obstacles"].is_array());
  EXPECT_TRUE(j["obstacles"].empty());
}

}  // namespace
}  // namespace tgboa::demo
