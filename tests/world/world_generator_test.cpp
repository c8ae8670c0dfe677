#include <gtest/gtest.h>

#include <cstdio>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/yaml_params.hpp"
#include "tgboa/world/world_file.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::world {
namespace {

const char* const kFirstObstacleOfSeed0 =
    "obstacles:\n  - sphere: {center: [35.96599942533096, 0.2717989572443327, 2.266712198321614], "
    "radius: 0.9721514930979356}\n";

TEST(WorldGenerator, SameSeedGivesTheSameWorldAndOtherSeedsDiffer) {
  const WorldGenParams p;
  const World a = generate_world(p, 42);
  const World b = generate_world(p, 42);
  EXPECT_EQ(world_to_yaml(a), world_to_yaml(b));
  EXPECT_NE(world_to_yaml(a), world_to_yaml(generate_world(p, 43)));
}

TEST(WorldGenerator, FirstObstacleOfSeedZeroIsPinned) {
  // Guards the promise that worlds do not depend on the standard library:
  // the draws come from raw mt19937 outputs, whose sequence the standard fixes.
  // Regenerate the expected text only on a deliberate generator change.
  const World w = generate_world(WorldGenParams{}, 0);
  ASSERT_FALSE(w.obstacles.empty());
  World first;
  first.obstacles.push_back(w.obstacles.front());
  EXPECT_EQ(world_to_yaml(first).substr(world_to_yaml(first).find("obstacles")), kFirstObstacleOfSeed0);
}

TEST(WorldGenerator, StartAndGoalLieOnTheCorridorAxis) {
  WorldGenParams p;
  p.distance_m = 45.0;
  p.altitude_m = 2.0;
  const World w = generate_world(p, 1);
  EXPECT_EQ(w.start_m, Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(w.goal_m, Eigen::Vector3d(45, 0, 2));
  EXPECT_EQ(static_cast<int>(w.obstacles.size()), p.obstacle_count());
}

TEST(WorldGenerator, RespectsKeepOutsAndTheCorridorForManySeeds) {
  WorldGenParams p;
  p.density_per_100m2 = 8.0;  // crowded, so the keep-outs are actually exercised
  for (std::uint32_t seed = 0; seed < 50; ++seed) {
    const World w = generate_world(p, seed);
    EXPECT_GE(clearance_m(w, w.start_m), p.start_keepout_m) << seed;
    EXPECT_GE(clearance_m(w, w.goal_m), p.goal_keepout_m) << seed;
    for (const Obstacle& o : w.obstacles) {
      // The corridor: x in [0, distance], |y| <= width / 2, z in [0, height].
      // Sample the obstacle's extreme points along each axis.
      Eigen::Vector3d lo, hi;
      switch (o.shape) {
        case Obstacle::Shape::kBox:
          lo = o.center_m - o.half_extents_m;
          hi = o.center_m + o.half_extents_m;
          break;
        case Obstacle::Shape::kPole:
          lo = {o.center_m.x() - o.radius_m, o.center_m.y() - o.radius_m, 0.0};
          hi = {o.center_m.x() + o.radius_m, o.center_m.y() + o.radius_m, o.height_m};
          break;
        case Obstacle::Shape::kSphere:
          lo = o.center_m.array() - o.radius_m;
          hi = o.center_m.array() + o.radius_m;
          break;
      }
      EXPECT_GE(lo.x(), -1e-9) << seed;
      EXPECT_LE(hi.x(), p.distance_m + 1e-9) << seed;
      EXPECT_GE(lo.y(), -0.5 * p.corridor_width_m - 1e-9) << seed;
      EXPECT_LE(hi.y(), 0.5 * p.corridor_width_m + 1e-9) << seed;
      EXPECT_GE(lo.z(), -1e-9) << seed;
      EXPECT_LE(hi.z(), p.corridor_height_m + 1e-9) << seed;
    }
  }
}

TEST(WorldGenerator, DefaultDensityBlocksTheStraightLineForMostSeeds) {
  // docs/world.md quotes this fraction; the test prints it and keeps it high.
  const WorldGenParams p;
  int blocked = 0;
  for (std::uint32_t seed = 0; seed < 100; ++seed) {
    const World w = generate_world(p, seed);
    if (segment_collides(w, w.start_m, w.goal_m, 0.25)) ++blocked;
  }
  std::printf("straight line start->goal within 0.25 m of an obstacle: %d of 100 seeds\n", blocked);
  EXPECT_GE(blocked, 70);
  EXPECT_LT(blocked, 100);  // and some worlds are open, so the default is no maze
}

TEST(WorldGenerator, ValidateNamesTheInconsistentKey) {
  auto key_of = [](const std::string& yaml) {
    WorldGenParams p;
    try {
      core::read_yaml_text(yaml, p, "test");
    } catch (const core::ConfigError& e) {
      return e.key();
    }
    return std::string("<none>");
  };
  EXPECT_EQ(key_of("altitude_m: 9\n"), "world.altitude_m");
  EXPECT_EQ(key_of("box_min_size_m: 3\n"), "world.box_min_size_m");
  EXPECT_EQ(key_of("pole_fraction: 0.7\nsphere_fraction: 0.5\n"), "world.sphere_fraction");
  EXPECT_EQ(key_of("corridor_height_m: 3\n"), "world.box_max_height_m");
  EXPECT_EQ(key_of("density_per_100m2: -1\n"), "density_per_100m2");  // range, from the table
  EXPECT_EQ(key_of("density: 2\n"), "density");                       // unknown key
  EXPECT_EQ(key_of("distance_m: 30\n"), "<none>");
}

}  // namespace
}  // namespace tgboa::world
