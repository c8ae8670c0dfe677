// `tgboa analyze IMAGE... [--config FILE] [--select K] [--json] [--overlay OUT.png]`
// Flags -> report::AnalyzeSettings -> report::analyze_images() (include/tgboa/
// report/analyze_run.hpp): the paper's per-frame algorithm on still images,
// reported as text or JSON. What stays here is what only the CLI knows: the
// profile and the checks on the arguments before anything is printed.

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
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
};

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
  sub->add_flag("--json", opt->json, "One JSON object per image on stdout");
  sub->add_option("--overlay", opt->overlay, "Write the annotated frame (PNG); several images get -1, -2, ... suffixes");
  registry.add(sub, [opt] { return run_analyze(*opt); });
}

}  // namespace tgboa::app
