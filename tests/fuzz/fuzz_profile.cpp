// libFuzzer target: arbitrary bytes as a YAML run profile, through the reader
// `tgboa --config FILE` uses (app::load_profile -> core::read_yaml_file ->
// core::read_yaml_text into app::Profile), then the profile -> pipeline
// mapping. core::ConfigError (bad YAML, unknown key, out of range: one line
// naming the key) is the expected rejection; any other exception, a crash or
// a hang is a bug.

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
    if (std::string(e.what()).empty()) __builtin_trap();  // a rejection must say why
    return 0;
  }
  // Accepted: it must be valid and map to a pipeline configuration.
  profile.validate();
  (void)tgboa::app::pipeline_config(profile, false);
  return 0;
}
