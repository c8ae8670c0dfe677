// libFuzzer target: arbitrary bytes as a YAML run profile, through the reader
// `tgboa --config FILE` uses (app::load_profile -> core::read_yaml_file ->
// core::read_yaml_text into app::Profile), then the profile -> pipeline
// mapping. core::ConfigError (bad YAML, unknown key, out of range: one
// non-empty line of printable ASCII naming the key) is the expected
// rejection; any other exception, an empty or unprintable message, a crash
// or a hang is a bug.

#include <cstddef>
#include <cstdint>
#include <string>

#include "tgboa/app/profile.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/yaml_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;  // profiles are small; deep YAML nesting is yaml-cpp's own business
  const std::string text(reinterpret_cast<const char*>(data), size);
  tgboa::app::Profile profile;
  try {
    tgboa::core::read_yaml_text(text, profile, "fuzz.yaml");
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
  // Accepted: it must be valid and map to a pipeline configuration.
  profile.validate();
  (void)tgboa::app::pipeline_config(profile, false);
  return 0;
}
