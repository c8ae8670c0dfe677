#pragma once
// The one exception type for bad settings: it names the offending key (for
// example "vision.min_object_area_px") so the CLI can print one clear line.
// Thrown only at configuration time, never from a hot path.
//
// The key and the message often quote user input (an unknown key, a value, a
// path), so both are passed through core::printable(): what() is always one
// line of printable ASCII, never cut at a NUL byte and never empty (a throw
// with neither key nor message says "invalid setting"). key() is the escaped
// key, which for every real key is the key itself. Callers still bound what
// they quote (printable(text, kQuoteMaxBytes)).

#include <stdexcept>
#include <string>

#include "tgboa/core/printable.hpp"

namespace tgboa::core {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& key, const std::string& message)
      : std::runtime_error(compose(key, message)), key_(printable(key)) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  static std::string compose(const std::string& key, const std::string& message) {
    std::string text = printable(message);
    if (text.empty()) text = "invalid setting";
    return key.empty() ? text : printable(key) + ": " + text;
  }

  std::string key_;
};

}  // namespace tgboa::core
