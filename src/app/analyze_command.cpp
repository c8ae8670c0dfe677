// `tgboa analyze IMAGE... [--config FILE] [--select K] [--attitude R,P] [--json] [--overlay OUT.png]`
// Flags -> report::AnalyzeSettings -> report::analyze_images() (include/tgboa/
// report/analyze_run.hpp): the paper's per-frame algorithm on still images,
// reported as text or JSON. What stays here is what only the CLI knows: the
// profile and the checks on the arguments before anything is printed.

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/report/analyze_run.hpp"

namespace tgboa::app {

namespace {

struct AnalyzeOptions {
  std::vector<std::string> images;
  std::string config;
  int select = 0;
  bool json = false;
  std::string overlay;
  std::string attitude;  // "ROLL,PITCH" in degrees; empty: a level camera
};

// "ROLL,PITCH" in degrees, each finite and within a half turn.
vision::CameraAttitude parse_attitude(const std::string& text) {
  const auto bad = [&text](const std::string& why) {
    return UsageError("--attitude " + text + ": " + why + " (ROLL,PITCH in degrees, e.g. 12,-5)");
  };
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) throw bad("needs two numbers");
  const auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      throw bad("'" + part + "' is not a number");
    }
    if (used != part.size() || !std::isfinite(v)) throw bad("'" + part + "' is not a number");
    if (std::abs(v) > 180.0) throw bad("'" + part + "' is beyond +-180 degrees");
    return v * std::numbers::pi / 180.0;
  };
  return vision::CameraAttitude{number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

report::AnalyzeSettings analyze_settings(const AnalyzeOptions& opt) {
  const Profile profile = load_profile(opt.config);
  if (!opt.overlay.empty()) {
    const std::filesystem::path dir = std::filesystem::path(opt.overlay).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
      throw UsageError("--overlay: directory " + dir.string() + " does not exist");
    }
  }
  // Check every path before printing anything, so a typo in the third image
  // does not leave two results and an error.
  for (const auto& path : opt.images) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw UsageError(path + ": no such image file");
  }
  report::AnalyzeSettings s;
  s.images = opt.images;
  s.vision = profile.vision;
  s.camera = profile.camera;
  s.plan = profile.plan;
  s.select_id = opt.select;
  if (!opt.attitude.empty()) {
    s.attitude = parse_attitude(opt.attitude);
    if (profile.vision.horizon != vision::Horizon::kAttitude) {
      throw UsageError("--attitude: the profile's vision.horizon is not attitude, so nothing would use it");
    }
  }
  s.json = opt.json;
  s.overlay_path = opt.overlay;
  return s;
}

int run_analyze(const AnalyzeOptions& opt) {
  const report::AnalyzeSettings settings = analyze_settings(opt);
  try {
    return report::analyze_images(settings, std::cout) ? kExitOk : kExitFailure;
  } catch (const report::SelectError& e) {
    throw UsageError(fmt::format("--select {}: the grid has only {} regions", e.select_id(), e.region_count()));
  } catch (const report::InputError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

void add_analyze_command(CLI::App& app, CommandRegistry& registry) {
  auto opt = std::make_shared<AnalyzeOptions>();
  CLI::App* sub = app.add_subcommand("analyze", "Run TGBOA on still images: threshold, objects, regions, trajectories");
  sub->add_option("images", opt->images, "Image files (PNG, JPEG, ...; colour is converted with luma weights)")
      ->required();
  sub->add_option("--config", opt->config, "YAML run profile (default: built-in, = pipelines/paper.yaml)");
  sub->add_option("--select", opt->select, "Fly region K instead of the selector's choice (reproduces the paper's runs)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--attitude", opt->attitude,
                  "ROLL,PITCH: the camera's attitude in degrees (FLU, pitch positive nose down) for every image, "
                  "where vision.horizon: attitude places the horizon; without it the camera is level");
  sub->add_flag("--json", opt->json, "One JSON object per image on stdout");
  sub->add_option("--overlay", opt->overlay, "Write the annotated frame (PNG); several images get -1, -2, ... suffixes");
  registry.add(sub, [opt] { return run_analyze(*opt); });
}

}  // namespace tgboa::app
