#pragma once
// Reads a settings struct from YAML through its visit() table (params.hpp).
// Missing keys keep their defaults; unknown keys, wrong types and values out of
// range throw ConfigError naming the full key path. What a message quotes of
// the input (keys, values, yaml-cpp's text) goes through core::printable():
// a NUL or control byte in a profile never cuts or breaks the line. Start-up only.

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <string_view>

#include "tgboa/core/params.hpp"
#include "tgboa/core/printable.hpp"

namespace tgboa::core {

class YamlParamReader {
 public:
  YamlParamReader(YAML::Node node, std::string prefix) : node_(std::move(node)), prefix_(std::move(prefix)) {}

  template <class T>
  void section(std::string_view key, T& sub, std::string_view /*description*/) {
    YAML::Node child = lookup(key);
    if (!child) return;
    if (child.IsNull()) return;  // "camera:" with nothing under it keeps the defaults
    if (!child.IsMap()) throw ConfigError(join_key(prefix_, key), "expected a mapping of settings");
    YamlParamReader reader(child, join_key(prefix_, key));
    sub.visit(reader);
    reader.finish();
  }

  void real(std::string_view key, double& value, RealRange range, std::string_view unit, std::string_view description);
  // A real that may also be the word "auto" (stored as NaN: the consumer derives it).
  void real_or_auto(std::string_view key, double& value, RealRange range, std::string_view unit,
                    std::string_view description);
  void integer(std::string_view key, int& value, IntRange range, std::string_view unit, std::string_view description);
  void flag(std::string_view key, bool& value, std::string_view description);
  void vec3(std::string_view key, Vec3Param& value, RealRange range, std::string_view unit, std::string_view description);
  void text(std::string_view key, std::string& value, std::string_view description);

  template <class E, std::size_t N>
  void choice(std::string_view key, E& value, const std::array<Choice<E>, N>& choices, std::string_view /*description*/) {
    YAML::Node child = lookup(key);
    if (!child) return;
    const std::string full = join_key(prefix_, key);
    const std::string word = scalar(child, full);
    std::string allowed;
    for (const auto& c : choices) {
      if (c.name == word) {
        value = c.value;
        return;
      }
      if (!allowed.empty()) allowed += ", ";
      allowed += c.name;
    }
    throw ConfigError(full, "'" + printable(word, kQuoteMaxBytes) + "' is not one of: " + allowed);
  }

  // Throws for every key present in the node that no visit() call asked for.
  void finish() const;

 private:
  YAML::Node lookup(std::string_view key);
  static std::string scalar(const YAML::Node& node, const std::string& full_key);
  double parse_real(const YAML::Node& node, const std::string& full_key) const;

  YAML::Node node_;
  std::string prefix_;
  std::set<std::string, std::less<>> seen_;
};

// Parses YAML text (for tests and inline profiles) or a file into a settings
// struct that has visit() and validate(). Throws ConfigError on any problem,
// including a file that cannot be read or parsed (key "" then, path in message).
template <class T>
void read_yaml_text(const std::string& text, T& out, const std::string& origin = "profile") {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("", printable(origin) + ": YAML parse error at line " + std::to_string(e.mark.line + 1) + ": " +
                              printable(e.msg, 4 * kQuoteMaxBytes));
  }
  if (root.IsNull()) {
    out.validate();
    return;
  }
  if (!root.IsMap()) throw ConfigError("", printable(origin) + ": the profile must be a YAML mapping");
  YamlParamReader reader(root, "");
  out.visit(reader);
  reader.finish();
  out.validate();
}

// Reads the whole file; throws ConfigError("", "<path>: cannot read ...") when it cannot.
[[nodiscard]] std::string read_text_file(const std::string& path);

template <class T>
void read_yaml_file(const std::string& path, T& out) {
  read_yaml_text(read_text_file(path), out, path);
}

}  // namespace tgboa::core
