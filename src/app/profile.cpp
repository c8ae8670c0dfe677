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

pipeline::PipelineConfig pipeline_config(const Profile& p, bool lock_step) {
  pipeline::PipelineConfig c;
  c.vision = p.vision;
  c.camera = p.camera;
  c.plan = p.plan;
  c.pipeline = p.pipeline;
  c.vehicle = p.vehicle;
  c.simulation = p.simulation;
  c.control = p.control;
  c.reference = p.reference;
  c.telemetry.progress_period_s = p.pipeline.progress_period_s;
  c.lock_step = lock_step;
  return c;
}

}  // namespace tgboa::app
