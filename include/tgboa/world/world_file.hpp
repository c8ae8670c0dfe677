#pragma once
// Worlds as small, strict YAML files (docs/world.md, pipelines/worlds/):
//
//   name: wall
//   start: [0, 0, 1.5]
//   goal: [40, 0, 1.5]
//   obstacles:
//     - box: {center: [20, 0, 1.5], size: [0.4, 6, 3]}
//     - pole: {base: [30, 1, 0], radius: 0.3, height: 5}
//     - sphere: {center: [35, -1, 2], radius: 1.0}
//
// Every problem throws core::ConfigError whose key is the exact location
// (for example "obstacles[2].box.size"): unknown keys, missing start or goal,
// wrong types or lengths, non-finite numbers, magnitudes above 1e6 m,
// non-positive sizes, more than kMaxObstacles obstacles. Parsing never
// crashes on any input (it is meant to be fuzzed). Start-up only.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "tgboa/world/world.hpp"

namespace tgboa::world {

inline constexpr std::size_t kMaxObstacles = 10000;
inline constexpr double kMaxCoordinateM = 1e6;           // larger is a typo, not a world
inline constexpr std::size_t kMaxWorldFileBytes = 8u << 20;  // 10000 obstacles need < 1 MiB
inline constexpr std::size_t kMaxNameLength = 256;

// origin names the text in messages (a path, or "inline").
[[nodiscard]] World parse_world_yaml(std::string_view text, std::string_view origin);
// Reads and parses a file; a file that cannot be read is a ConfigError with
// key "" and the path in the message. A world without a name takes the file stem.
[[nodiscard]] World load_world(const std::filesystem::path& path);
// Writes a world in the same format; numbers with 17 significant digits, so
// parse_world_yaml(world_to_yaml(w)) reproduces w exactly.
[[nodiscard]] std::string world_to_yaml(const World& world);

}  // namespace tgboa::world
