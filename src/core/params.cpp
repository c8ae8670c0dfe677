#include "tgboa/core/params.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "tgboa/core/param_docs.hpp"
#include "tgboa/core/printable.hpp"
#include "tgboa/core/yaml_params.hpp"

namespace tgboa::core {

std::string format_number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{:.6g}", value);
  return s;
}

void check_range(const std::string& key, double value, RealRange range, std::string_view unit) {
  if (!std::isfinite(value)) throw ConfigError(key, "must be a finite number");
  if (value < range.min || value > range.max) {
    throw ConfigError(key, fmt::format("{} is out of range [{}, {}]{}{}", format_number(value), format_number(range.min),
                                       format_number(range.max), unit.empty() ? "" : " ", unit));
  }
}

void check_range(const std::string& key, long long value, IntRange range, std::string_view unit) {
  if (value < range.min || value > range.max) {
    throw ConfigError(key, fmt::format("{} is out of range [{}, {}]{}{}", value, range.min, range.max,
                                       unit.empty() ? "" : " ", unit));
  }
}

std::string MarkdownParamWriter::range_text(double lo, double hi) {
  return "[" + format_number(lo) + ", " + format_number(hi) + "]";
}

YAML::Node YamlParamReader::lookup(std::string_view key) {
  seen_.emplace(key);
  return node_[std::string(key)];
}

std::string YamlParamReader::scalar(const YAML::Node& node, const std::string& full_key) {
  if (!node.IsScalar()) throw ConfigError(full_key, "expected a single value");
  return node.Scalar();
}

double YamlParamReader::parse_real(const YAML::Node& node, const std::string& full_key) const {
  const std::string text = scalar(node, full_key);
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(full_key, "'" + printable(text, kQuoteMaxBytes) + "' is not a number");
  }
  return value;
}

void YamlParamReader::real(std::string_view key, double& value, RealRange range, std::string_view unit,
                           std::string_view /*description*/) {
  YAML::Node child = lookup(key);
  if (!child) return;
  const std::string full = join_key(prefix_, key);
  const double v = parse_real(child, full);
  check_range(full, v, range, unit);
  value = v;
}

void YamlParamReader::real_or_auto(std::string_view key, double& value, RealRange range, std::string_view unit,
                                   std::string_view description) {
  YAML::Node child = lookup(key);
  if (!child) return;
  if (child.IsScalar() && child.Scalar() == "auto") {
    value = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  real(key, value, range, unit, description);
}

void YamlParamReader::integer(std::string_view key, int& value, IntRange range, std::string_view unit,
                              std::string_view /*description*/) {
  YAML::Node child = lookup(key);
  if (!child) return;
  const std::string full = join_key(prefix_, key);
  const std::string text = scalar(child, full);
  long long v = 0;
  try {
    v = child.as<long long>();
  } catch (const YAML::Exception&) {
    throw ConfigError(full, "'" + printable(text, kQuoteMaxBytes) + "' is not an integer");
  }
  check_range(full, v, range, unit);
  value = static_cast<int>(v);
}

void YamlParamReader::flag(std::string_view key, bool& value, std::string_view /*description*/) {
  YAML::Node child = lookup(key);
  if (!child) return;
  const std::string full = join_key(prefix_, key);
  const std::string text = scalar(child, full);
  try {
    value = child.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError(full, "'" + printable(text, kQuoteMaxBytes) + "' is not true or false");
  }
}

void YamlParamReader::vec3(std::string_view key, Vec3Param& value, RealRange range, std::string_view unit,
                           std::string_view /*description*/) {
  YAML::Node child = lookup(key);
  if (!child) return;
  const std::string full = join_key(prefix_, key);
  if (!child.IsSequence() || child.size() != 3) throw ConfigError(full, "expected a list of three numbers [x, y, z]");
  Vec3Param v{};
  for (std::size_t i = 0; i < 3; ++i) {
    v[i] = parse_real(child[i], full);
    check_range(full, v[i], range, unit);
  }
  value = v;
}

void YamlParamReader::text(std::string_view key, std::string& value, std::string_view /*description*/) {
  YAML::Node child = lookup(key);
  if (!child) return;
  value = scalar(child, join_key(prefix_, key));
}

void YamlParamReader::finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    // A complex key ("? [a, b]: 1") has no name; as<std::string>() would throw yaml-cpp's own exception.
    if (!it->first.IsScalar()) throw ConfigError(prefix_, "keys must be plain names, not lists or maps");
    const std::string key = it->first.as<std::string>();
    // The key is the user's: a NUL in it once cut the whole message to "" (tests/fuzz/README.md).
    if (seen_.find(key) == seen_.end()) {
      throw ConfigError(join_key(prefix_, key.empty() ? "\"\"" : printable(key, kQuoteMaxBytes)), "unknown key");
    }
  }
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("", printable(path) + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError("", printable(path) + ": read error");
  return ss.str();
}

}  // namespace tgboa::core
