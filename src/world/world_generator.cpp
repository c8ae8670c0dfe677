#include "tgboa/world/world_generator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "seeded_uniform.hpp"

namespace tgboa::world {

namespace {

void check_order(const char* lo_key, double lo, const char* hi_key, double hi) {
  if (lo > hi) {
    throw core::ConfigError(core::join_key("world", lo_key),
                            fmt::format("{} is above world.{} = {}", core::format_number(lo), hi_key,
                                        core::format_number(hi)));
  }
}

void check_fits(const char* key, double extent_m, const char* limit_key, double limit_m, const char* what) {
  if (extent_m > limit_m) {
    throw core::ConfigError(core::join_key("world", key),
                            fmt::format("{} {} m does not fit in world.{} = {} m", what, core::format_number(extent_m),
                                        limit_key, core::format_number(limit_m)));
  }
}

// Draws one obstacle of the corridor; keep-outs are checked by the caller.
Obstacle draw_obstacle(const WorldGenParams& p, std::mt19937& rng) {
  using detail::uniform;
  const double kind = detail::uniform01(rng);
  const double half_w = 0.5 * p.corridor_width_m;
  if (kind < p.pole_fraction) {
    const double r = uniform(rng, p.pole_min_radius_m, p.pole_max_radius_m);
    const double h = uniform(rng, p.pole_min_height_m, p.pole_max_height_m);
    const double x = uniform(rng, r, p.distance_m - r);
    const double y = uniform(rng, -half_w + r, half_w - r);
    return Obstacle::pole(x, y, r, h);
  }
  if (kind < p.pole_fraction + p.sphere_fraction) {
    const double r = uniform(rng, p.sphere_min_radius_m, p.sphere_max_radius_m);
    const double x = uniform(rng, r, p.distance_m - r);
    const double y = uniform(rng, -half_w + r, half_w - r);
    const double z = uniform(rng, r, p.corridor_height_m - r);
    return Obstacle::sphere({x, y, z}, r);
  }
  const double sx = uniform(rng, p.box_min_size_m, p.box_max_size_m);
  const double sy = uniform(rng, p.box_min_size_m, p.box_max_size_m);
  const double sz = uniform(rng, p.box_min_height_m, p.box_max_height_m);
  const double x = uniform(rng, 0.5 * sx, p.distance_m - 0.5 * sx);
  const double y = uniform(rng, -half_w + 0.5 * sy, half_w - 0.5 * sy);
  return Obstacle::box({x, y, 0.5 * sz}, {sx, sy, sz});  // standing on the ground
}

}  // namespace

void WorldGenParams::validate() const {
  check_order("altitude_m", altitude_m, "corridor_height_m", corridor_height_m);
  if (pole_fraction + sphere_fraction > 1.0) {
    throw core::ConfigError("world.sphere_fraction", "pole_fraction + sphere_fraction must not exceed 1");
  }
  check_order("box_min_size_m", box_min_size_m, "box_max_size_m", box_max_size_m);
  check_order("box_min_height_m", box_min_height_m, "box_max_height_m", box_max_height_m);
  check_order("pole_min_radius_m", pole_min_radius_m, "pole_max_radius_m", pole_max_radius_m);
  check_order("pole_min_height_m", pole_min_height_m, "pole_max_height_m", pole_max_height_m);
  check_order("sphere_min_radius_m", sphere_min_radius_m, "sphere_max_radius_m", sphere_max_radius_m);
  const double extent_m = std::min(corridor_width_m, distance_m);
  check_fits("box_max_size_m", box_max_size_m, "corridor_width_m", extent_m, "a box edge of");
  check_fits("box_max_height_m", box_max_height_m, "corridor_height_m", corridor_height_m, "a box height of");
  check_fits("pole_max_radius_m", 2.0 * pole_max_radius_m, "corridor_width_m", extent_m, "a pole diameter of");
  check_fits("pole_max_height_m", pole_max_height_m, "corridor_height_m", corridor_height_m, "a pole height of");
  check_fits("sphere_max_radius_m", 2.0 * sphere_max_radius_m, "corridor_width_m", extent_m, "a sphere diameter of");
  check_fits("sphere_max_radius_m", 2.0 * sphere_max_radius_m, "corridor_height_m", corridor_height_m,
             "a sphere diameter of");
  if (obstacle_count() > 10000) {
    throw core::ConfigError("world.density_per_100m2", fmt::format("asks for {} obstacles; at most 10000",
                                                                   obstacle_count()));
  }
}

int WorldGenParams::obstacle_count() const noexcept {
  const double n = std::round(density_per_100m2 * distance_m * corridor_width_m / 100.0);
  return n > 1e9 ? 1000000000 : static_cast<int>(n);  // ranges keep n finite and >= 0
}

World generate_world(const WorldGenParams& p, std::uint32_t seed) {
  p.validate();
  World w;
  w.name = fmt::format("generated-{}", seed);
  w.start_m = {0.0, 0.0, p.altitude_m};
  w.goal_m = {p.distance_m, 0.0, p.altitude_m};
  std::mt19937 rng(seed);
  const int count = p.obstacle_count();
  w.obstacles.reserve(static_cast<std::size_t>(count));
  // Rejection sampling against the keep-outs; an obstacle that finds no place
  // in kAttempts draws is dropped, so a crowded corridor still terminates.
  constexpr int kAttempts = 64;
  for (int i = 0; i < count; ++i) {
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      const Obstacle o = draw_obstacle(p, rng);
      if (o.signed_distance_m(w.start_m) >= p.start_keepout_m && o.signed_distance_m(w.goal_m) >= p.goal_keepout_m) {
        w.obstacles.push_back(o);
        break;
      }
    }
  }
  return w;
}

}  // namespace tgboa::world
