#pragma once
// Declarative parameter tables (in the spirit of PX4's *_params.yaml).
//
// Every settings struct lists its parameters once, in a member template
//
//   template <class V> void visit(V& v) {
//     v.integer("min_object_area_px", min_object_area_px, {0, 1 << 24}, "px", "Smaller objects are ignored");
//   }
//
// with the default held by the member initialiser. Visitors then read YAML
// (range-checked, unknown keys rejected with the full key path), write the
// markdown reference in docs/, or dump the effective values as JSON. Reading
// happens once at start-up into a const struct, so the hot path never looks a
// setting up by name.

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "tgboa/core/config_error.hpp"

namespace tgboa::core {

struct RealRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};
struct IntRange {
  long long min = std::numeric_limits<int>::min();
  long long max = std::numeric_limits<int>::max();
};

template <class E>
struct Choice {
  std::string_view name;
  E value;
};

using Vec3Param = std::array<double, 3>;

// Joins a parent path and a key with a dot.
[[nodiscard]] inline std::string join_key(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  std::string out(prefix);
  out += '.';
  out += key;
  return out;
}

// Formats a double the way the docs and error messages show it.
[[nodiscard]] std::string format_number(double value);

// Checks a value against a range; throws ConfigError naming the key.
void check_range(const std::string& key, double value, RealRange range, std::string_view unit);
void check_range(const std::string& key, long long value, IntRange range, std::string_view unit);

}  // namespace tgboa::core
