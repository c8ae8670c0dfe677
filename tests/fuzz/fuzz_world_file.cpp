// libFuzzer target: arbitrary bytes as a world file (tgboa demo --world),
// through world::parse_world_yaml. core::ConfigError (one non-empty line of
// printable ASCII naming the key) is the expected rejection; any other
// exception, an empty or unprintable message, a crash or a hang is a bug.
// An accepted world must round-trip through world_to_yaml and be usable:
// clearance and collision queries on it are finite or +inf, never NaN.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "tgboa/core/config_error.hpp"
#include "tgboa/world/world.hpp"
#include "tgboa/world/world_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  tgboa::world::World w;
  try {
    w = tgboa::world::parse_world_yaml(text, "fuzz.yaml");
  } catch (const tgboa::core::ConfigError& e) {
    // A rejection says why, on one line the terminal shows as it is: never
    // empty, no NUL, control or non-ASCII byte (core::printable escapes them).
    const std::string what = e.what();
    if (what.empty()) __builtin_trap();
    for (const char c : what) {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) __builtin_trap();
    }
    return 0;
  }
  const tgboa::world::World again = tgboa::world::parse_world_yaml(tgboa::world::world_to_yaml(w), "again.yaml");
  if (again.obstacles.size() != w.obstacles.size()) __builtin_trap();
  if (std::isnan(tgboa::world::clearance_m(w, w.start_m))) __builtin_trap();
  (void)tgboa::world::segment_collides(w, w.start_m, w.goal_m, 0.25);
  return 0;
}
