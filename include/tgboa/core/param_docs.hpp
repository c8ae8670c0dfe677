#pragma once
// Visitors that describe a settings table instead of reading one: the markdown
// reference in docs/configuration.md and the effective settings as JSON (put
// into run summaries so a result always says what produced it). Start-up only.

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <string_view>
#include <utility>

#include "tgboa/core/params.hpp"

namespace tgboa::core {

class MarkdownParamWriter {
 public:
  explicit MarkdownParamWriter(std::string prefix = "") : prefix_(std::move(prefix)) {}

  template <class T>
  void section(std::string_view key, T& sub, std::string_view description) {
    const std::string full = join_key(prefix_, key);
    out_ += "\n### `" + full + "`\n\n" + std::string(description) + "\n\n";
    out_ += "| key | default | range | unit | description |\n|---|---|---|---|---|\n";
    MarkdownParamWriter child(full);
    sub.visit(child);
    out_ += child.rows_;
    out_ += child.out_;
  }
  void real(std::string_view key, double& value, RealRange range, std::string_view unit, std::string_view description) {
    row(key, format_number(value), range_text(range.min, range.max), unit, description);
  }
  void real_or_auto(std::string_view key, double& value, RealRange range, std::string_view unit,
                    std::string_view description) {
    row(key, std::isnan(value) ? "auto" : format_number(value), range_text(range.min, range.max) + " or auto", unit,
        description);
  }
  void integer(std::string_view key, int& value, IntRange range, std::string_view unit, std::string_view description) {
    row(key, std::to_string(value), "[" + std::to_string(range.min) + ", " + std::to_string(range.max) + "]", unit,
        description);
  }
  void flag(std::string_view key, bool& value, std::string_view description) {
    row(key, value ? "true" : "false", "true, false", "", description);
  }
  void vec3(std::string_view key, Vec3Param& value, RealRange range, std::string_view unit, std::string_view description) {
    row(key, "[" + format_number(value[0]) + ", " + format_number(value[1]) + ", " + format_number(value[2]) + "]",
        "each " + range_text(range.min, range.max), unit, description);
  }
  void text(std::string_view key, std::string& value, std::string_view description) {
    row(key, value.empty() ? "\"\"" : value, "text", "", description);
  }
  template <class E, std::size_t N>
  void choice(std::string_view key, E& value, const std::array<Choice<E>, N>& choices, std::string_view description) {
    std::string names;
    std::string current;
    for (const auto& c : choices) {
      if (!names.empty()) names += ", ";
      names += c.name;
      if (c.value == value) current = c.name;
    }
    row(key, current, names, "", description);
  }

  [[nodiscard]] std::string markdown() const { return rows_ + out_; }

 private:
  static std::string range_text(double lo, double hi);
  void row(std::string_view key, const std::string& def, const std::string& range, std::string_view unit,
           std::string_view description) {
    rows_ += "| `" + std::string(key) + "` | " + def + " | " + range + " | " + std::string(unit) + " | " +
             std::string(description) + " |\n";
  }

  std::string prefix_;
  std::string rows_;
  std::string out_;
};

class JsonParamWriter {
 public:
  template <class T>
  void section(std::string_view key, T& sub, std::string_view /*description*/) {
    JsonParamWriter child;
    sub.visit(child);
    json_[std::string(key)] = std::move(child.json_);
  }
  void real(std::string_view key, double& value, RealRange, std::string_view, std::string_view) {
    json_[std::string(key)] = value;
  }
  void real_or_auto(std::string_view key, double& value, RealRange, std::string_view, std::string_view) {
    if (std::isnan(value)) {
      json_[std::string(key)] = "auto";
    } else {
      json_[std::string(key)] = value;
    }
  }
  void integer(std::string_view key, int& value, IntRange, std::string_view, std::string_view) {
    json_[std::string(key)] = value;
  }
  void flag(std::string_view key, bool& value, std::string_view) { json_[std::string(key)] = value; }
  void vec3(std::string_view key, Vec3Param& value, RealRange, std::string_view, std::string_view) {
    json_[std::string(key)] = {value[0], value[1], value[2]};
  }
  void text(std::string_view key, std::string& value, std::string_view) { json_[std::string(key)] = value; }
  template <class E, std::size_t N>
  void choice(std::string_view key, E& value, const std::array<Choice<E>, N>& choices, std::string_view) {
    for (const auto& c : choices) {
      if (c.value == value) json_[std::string(key)] = std::string(c.name);
    }
  }
  [[nodiscard]] const nlohmann::json& json() const noexcept { return json_; }

 private:
  nlohmann::json json_ = nlohmann::json::object();
};

// Convenience: the effective settings of a struct with visit() as JSON.
template <class T>
[[nodiscard]] nlohmann::json params_to_json(const T& params) {
  JsonParamWriter writer;
  T copy = params;  // visit() takes non-const references
  copy.visit(writer);
  return writer.json();
}

}  // namespace tgboa::core
