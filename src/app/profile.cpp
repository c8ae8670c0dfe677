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

Profile demo_profile() {
  Profile p;
  p.reference.mode = plan::ReferenceMode::kCruise;
  p.pipeline.replan = pipeline::ReplanMode::kBetter;
  p.pipeline.escape_after_s = 2.0;
  p.pipeline.progress_period_s = 1.0;
  p.vision.min_contrast_levels = 50;
  p.vision.uniform_object_level = 128;
  p.vision.safety_margin_px = 16;
  p.plan.clearance_weight_rad = 0.4;
  p.validate();
  return p;
}

Profile load_demo_profile(const std::string& path) {
  Profile profile = demo_profile();
  if (!path.empty()) core::read_yaml_file(path, profile);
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
