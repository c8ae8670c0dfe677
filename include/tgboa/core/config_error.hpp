#pragma once
// The one exception type for bad settings: it names the offending key (for
// example "vision.min_object_area_px") so the CLI can print one clear line.
// Thrown only at configuration time, never from a hot path.

#include <stdexcept>
#include <string>

namespace tgboa::core {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& message)
      : std::runtime_error(key.empty() ? message : key + ": " + message), key_(std::move(key)) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

}  // namespace tgboa::core
