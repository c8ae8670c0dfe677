#include <gtest/gtest.h>

#include "tgboa/app/profile.hpp"
#include "tgboa/core/param_docs.hpp"
#include "tgboa/core/yaml_params.hpp"

namespace tgboa::app {
namespace {

TEST(Profile, PaperYamlEqualsTheBuiltInDefault) {
  const Profile from_file = load_profile(std::string(TGBOA_SOURCE_DIR) + "/pipelines/paper.yaml");
  EXPECT_EQ(core::params_to_json(from_file), core::params_to_json(Profile{}));
}

TEST(Profile, DemoYamlOnThePaperProfileEqualsTheBuiltInDemoProfile) {
  Profile from_file;
  core::read_yaml_file(std::string(TGBOA_SOURCE_DIR) + "/pipelines/demo.yaml", from_file);
  EXPECT_EQ(core::params_to_json(from_file), core::params_to_json(demo_profile()));
  EXPECT_NE(core::params_to_json(demo_profile()), core::params_to_json(Profile{}));
}

TEST(Profile, NaturalYamlSplitsAtTheHorizonAndRendersNaturalScenes) {
  const Profile natural = load_demo_profile(std::string(TGBOA_SOURCE_DIR) + "/pipelines/natural.yaml");
  EXPECT_EQ(natural.vision.horizon, vision::Horizon::kLevel);
  EXPECT_EQ(natural.vision.ground_threshold, vision::GroundThreshold::kRowMedian);
  EXPECT_EQ(natural.render.style, world::RenderStyle::kNatural);
  // Only vision and render differ from the demo profile.
  Profile same = natural;
  same.vision = demo_profile().vision;
  same.render = demo_profile().render;
  EXPECT_EQ(core::params_to_json(same), core::params_to_json(demo_profile()));
}

TEST(Profile, ConfigurationReferenceIsUpToDate) {
  // docs/configuration.md embeds the generated table; regenerate it with
  // `tgboa params --markdown` when this fails.
  core::MarkdownParamWriter writer;
  Profile p;
  p.visit(writer);
  const std::string doc = core::read_text_file(std::string(TGBOA_SOURCE_DIR) + "/docs/configuration.md");
  EXPECT_NE(doc.find(writer.markdown()), std::string::npos)
      << "docs/configuration.md is stale; run: tgboa params --markdown";
}

TEST(Profile, RejectsAZeroGoalDirection) {
  Profile p;
  EXPECT_THROW(core::read_yaml_text("plan:\n  goal_direction: [0, 0, 0]\n", p), core::ConfigError);
}

}  // namespace
}  // namespace tgboa::app
