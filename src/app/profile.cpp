#include "tgboa/app/profile.hpp"

#include "tgboa/core/yaml_params.hpp"

namespace tgboa::app {

Profile load_profile(const std::string& path) {
  Profile profile;
  if (path.empty()) {
    profile.validate();
    return profile;
  }
  core::read_yaml_file(path, profile);
  return profile;
}

}  // namespace tgboa::app
