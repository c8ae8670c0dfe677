#pragma once
// Seeded random worlds for closed-loop flights: a straight corridor along
// world x from the start (x = 0) to the goal (x = distance_m), both on the
// corridor axis at altitude_m, with obstacles inside the corridor. The
// default density blocks the straight line start -> goal for most seeds
// (docs/world.md gives the measured fraction) while leaving room to go round
// or over, so a flight that reaches the goal has had to avoid something.
// generate_world(params, seed) depends only on its arguments: the uniform
// draws are made from raw std::mt19937 outputs (whose sequence the standard
// fixes), not from std::uniform_real_distribution (whose algorithm it does not).

#include <cstdint>

#include "tgboa/core/params.hpp"
#include "tgboa/world/world.hpp"

namespace tgboa::world {

struct WorldGenParams {
  double distance_m = 60.0;
  double corridor_width_m = 8.0;
  double corridor_height_m = 5.0;
  double altitude_m = 1.5;
  double density_per_100m2 = 2.0;
  double pole_fraction = 0.4;
  double sphere_fraction = 0.2;
  double box_min_size_m = 0.4;
  double box_max_size_m = 2.0;
  double box_min_height_m = 1.0;
  double box_max_height_m = 4.0;
  double pole_min_radius_m = 0.1;
  double pole_max_radius_m = 0.4;
  double pole_min_height_m = 2.5;
  double pole_max_height_m = 5.0;
  double sphere_min_radius_m = 0.4;
  double sphere_max_radius_m = 1.2;
  double start_keepout_m = 4.0;
  double goal_keepout_m = 3.0;

  template <class V>
  void visit(V& v) {
    v.real("distance_m", distance_m, {1.0, 10000.0}, "m", "Goal distance along world x; start at x = 0");
    v.real("corridor_width_m", corridor_width_m, {1.0, 1000.0}, "m",
           "Width (world y) of the corridor the obstacles stand in, centred on the start-goal line");
    v.real("corridor_height_m", corridor_height_m, {1.0, 1000.0}, "m",
           "Height of the corridor: no obstacle reaches above it, so going over is always possible");
    v.real("altitude_m", altitude_m, {0.1, 1000.0}, "m", "Altitude (world z) of start and goal");
    v.real("density_per_100m2", density_per_100m2, {0.0, 1000.0}, "1/100 m^2",
           "Obstacles per 100 m^2 of corridor floor (distance_m x corridor_width_m), rounded to a count");
    v.real("pole_fraction", pole_fraction, {0.0, 1.0}, "", "Share of obstacles that are poles");
    v.real("sphere_fraction", sphere_fraction, {0.0, 1.0}, "",
           "Share of obstacles that are spheres; the rest are boxes");
    v.real("box_min_size_m", box_min_size_m, {0.01, 1000.0}, "m", "Smallest horizontal box edge");
    v.real("box_max_size_m", box_max_size_m, {0.01, 1000.0}, "m", "Largest horizontal box edge");
    v.real("box_min_height_m", box_min_height_m, {0.01, 1000.0}, "m", "Lowest box (boxes stand on the ground)");
    v.real("box_max_height_m", box_max_height_m, {0.01, 1000.0}, "m", "Tallest box");
    v.real("pole_min_radius_m", pole_min_radius_m, {0.01, 100.0}, "m", "Thinnest pole");
    v.real("pole_max_radius_m", pole_max_radius_m, {0.01, 100.0}, "m", "Thickest pole");
    v.real("pole_min_height_m", pole_min_height_m, {0.01, 1000.0}, "m", "Shortest pole");
    v.real("pole_max_height_m", pole_max_height_m, {0.01, 1000.0}, "m", "Tallest pole");
    v.real("sphere_min_radius_m", sphere_min_radius_m, {0.01, 100.0}, "m",
           "Smallest sphere; spheres float anywhere between the ground and the corridor top");
    v.real("sphere_max_radius_m", sphere_max_radius_m, {0.01, 100.0}, "m", "Largest sphere");
    v.real("start_keepout_m", start_keepout_m, {0.0, 1000.0}, "m",
           "No obstacle surface is closer than this to the start, so the first frames have room to plan");
    v.real("goal_keepout_m", goal_keepout_m, {0.0, 1000.0}, "m",
           "No obstacle surface is closer than this to the goal, so the goal can be reached");
  }
  // Throws core::ConfigError (key prefixed "world.") for inconsistent ranges
  // or obstacles that could not fit in the corridor.
  void validate() const;
  // The number of obstacles generate_world aims for (some may be dropped if
  // the keep-outs leave no room for them).
  [[nodiscard]] int obstacle_count() const noexcept;
};

// Validates params first (core::ConfigError). The world is named "generated-<seed>".
[[nodiscard]] World generate_world(const WorldGenParams& params, std::uint32_t seed);

}  // namespace tgboa::world
