// `tgboa analyze IMAGE... [--config FILE] [--select K] [--json] [--overlay OUT.png]`
// The paper's per-frame algorithm on still images: threshold, objects, free
// and blocked regions, the trajectory table (Tables 3-5) and the selection.

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "image_io.hpp"
#include "overlay.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/plan/equations.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::app {

namespace {

struct AnalyzeOptions {
  std::vector<std::string> images;
  std::string config;
  int select = 0;
  bool json = false;
  std::string overlay;
};

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string id_list(const plan::FrameAnalysis& a, bool free) {
  std::string s;
  for (int i = 0; i < a.occupancy.region_count; ++i) {
    if (a.occupancy.is_free(i) != free) continue;
    s += (s.empty() ? "R" : " R") + std::to_string(i + 1);
  }
  return s.empty() ? "none" : s;
}

nlohmann::json to_json(const std::string& path, const cv::Mat& gray, const plan::FrameAnalyzer& analyzer,
                       const plan::FrameAnalysis& a) {
  using nlohmann::json;
  json j;
  j["image"] = {{"path", path}, {"width", gray.cols}, {"height", gray.rows}};
  j["threshold"] = a.threshold;
  json objects = json::array();
  for (std::size_t i = 0; i < a.components.objects.size(); ++i) {
    if (!analyzer.correlator().kept(static_cast<int>(i))) continue;
    const auto& o = a.components.objects[i];
    objects.push_back({{"area", o.area_px},
                       {"bbox", {o.left_px, o.top_px, o.width_px, o.height_px}},
                       {"centroid", {o.centroid_u_px, o.centroid_v_px}}});
  }
  j["objects"] = objects;
  j["ignored_objects"] = static_cast<int>(a.components.objects.size()) - a.occupancy.kept_objects;
  json regions = json::array();
  json free_ids = json::array();
  json blocked_ids = json::array();
  json trajectories = json::array();
  const auto& grid = analyzer.grid();
  for (int i = 0; i < grid.region_count(); ++i) {
    const auto& r = grid.region(i);
    const bool free = a.occupancy.is_free(i);
    regions.push_back({{"id", r.id},
                       {"rect", {r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px}},
                       {"centre_px", {r.centre_u_px, r.centre_v_px}},
                       {"overlap_px", a.occupancy.overlap_px[static_cast<std::size_t>(i)]},
                       {"free", free},
                       {"target_m", vec_json(analyzer.planner().target_m(i))},
                       {"goal_angle_rad", analyzer.planner().selector().goal_angle_rad(i)},
                       {"cost", analyzer.planner().selector().cost(i)}});
    (free ? free_ids : blocked_ids).push_back(r.id);
    if (free) {
      const auto t = analyzer.planner().trajectory_to(i, Eigen::Vector3d::Zero());
      trajectories.push_back({{"region", r.id},
                              {"vector_m", vec_json(t.vector_m)},
                              {"vector", plan::vector_equation(t)},
                              {"parametric", plan::parametric_equations(t)},
                              {"symmetric", plan::symmetric_equations(t)}});
    }
  }
  j["regions"] = regions;
  j["free"] = free_ids;
  j["blocked"] = blocked_ids;
  j["trajectories"] = trajectories;
  j["select_reason"] = plan::to_string(a.plan.reason);
  if (a.plan.kind == plan::PlanKind::kGo) {
    const auto& t = a.plan.trajectory;
    json waypoints = json::array();
    for (int i = 0; i < t.waypoint_count; ++i) waypoints.push_back(vec_json(t.waypoints_m[static_cast<std::size_t>(i)]));
    j["selected"] = a.plan.selected_id();
    j["trajectory"] = {{"region", t.region_id},
                       {"origin_m", vec_json(t.origin_m)},
                       {"vector_m", vec_json(t.vector_m)},
                       {"waypoints_m", waypoints},
                       {"hold_s", t.hold_s}};
  } else {
    j["selected"] = nullptr;
    j["trajectory"] = nullptr;
  }
  j["timing_us"] = {{"binarize", a.timing_us.binarize},
                    {"label", a.timing_us.label},
                    {"correlate", a.timing_us.correlate},
                    {"plan", a.timing_us.plan},
                    {"total", a.timing_us.total}};
  return j;
}

void print_human(std::ostream& out, const std::string& path, const cv::Mat& gray, const plan::FrameAnalyzer& analyzer,
                 const plan::FrameAnalysis& a, const Profile& profile) {
  out << fmt::format("image: {} ({}x{})\n", path, gray.cols, gray.rows);
  out << fmt::format("threshold: {} (Otsu, {} objects)\n", a.threshold,
                     profile.vision.polarity == vision::Polarity::kBright ? "bright" : "dark");
  const auto& objects = a.components.objects;
  out << fmt::format("objects: {}", a.occupancy.kept_objects);
  if (static_cast<int>(objects.size()) > a.occupancy.kept_objects) {
    out << fmt::format(" ({} below {} px ignored)", static_cast<int>(objects.size()) - a.occupancy.kept_objects,
                       profile.vision.min_object_area_px);
  }
  out << "\n";
  constexpr std::size_t kMaxListed = 20;
  std::size_t listed = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!analyzer.correlator().kept(static_cast<int>(i))) continue;
    if (listed == 0) out << fmt::format("  {:>4}  {:>8}  {:<24}  {}\n", "#", "area_px", "bbox [x, y, w, h]", "centroid [u, v]");
    if (++listed > kMaxListed) {
      out << fmt::format("  ... {} more (see --json)\n", a.occupancy.kept_objects - static_cast<int>(kMaxListed));
      break;
    }
    const auto& o = objects[i];
    out << fmt::format("  {:>4}  {:>8}  {:<24}  [{:.1f}, {:.1f}]\n", listed, o.area_px,
                       fmt::format("[{}, {}, {}, {}]", o.left_px, o.top_px, o.width_px, o.height_px), o.centroid_u_px,
                       o.centroid_v_px);
  }
  out << "free:    " << id_list(a, true) << "\n";
  out << "blocked: " << id_list(a, false) << "\n";
  if (a.occupancy.free_count > 0) {
    out << fmt::format("\n  {:<5} {:<40} {:<36} {}\n", "Region", "Vector equation (m)", "Parametric equations (m)",
                       "Symmetric equations (m)");
    for (int i = 0; i < a.occupancy.region_count; ++i) {
      if (!a.occupancy.is_free(i)) continue;
      const auto t = analyzer.planner().trajectory_to(i, Eigen::Vector3d::Zero());
      const bool chosen = a.plan.kind == plan::PlanKind::kGo && a.plan.selected_index == i;
      out << fmt::format("{} {:<5} {:<40} {:<36} {}\n", chosen ? "*" : " ", "R" + std::to_string(i + 1),
                         plan::vector_equation(t), plan::parametric_equations(t), plan::symmetric_equations(t));
    }
  }
  out << "\n";
  if (a.plan.kind == plan::PlanKind::kGo) {
    const auto& t = a.plan.trajectory;
    out << fmt::format("selected: R{} ({}), goal angle {:.1f} deg, cost {:.4f}\n", a.plan.selected_id(),
                       plan::to_string(a.plan.reason),
                       analyzer.planner().selector().goal_angle_rad(a.plan.selected_index) * 180.0 / 3.14159265358979,
                       a.plan.cost);
    out << "reference:";
    for (int i = 0; i < t.waypoint_count; ++i) {
      const auto& w = t.waypoints_m[static_cast<std::size_t>(i)];
      out << fmt::format(" ({}, {}, {})", plan::format_metres(w.x()), plan::format_metres(w.y()),
                         plan::format_metres(w.z()));
    }
    out << fmt::format(", each held {} s\n", t.hold_s);
  } else {
    out << fmt::format("selected: none, HOLD ({})\n", plan::to_string(a.plan.reason));
  }
  out << fmt::format("timing: binarize {:.0f} us, label {:.0f} us, correlate {:.0f} us, plan {:.0f} us, total {:.0f} us"
                     " (paper: 21-28 ms in MATLAB)\n",
                     a.timing_us.binarize, a.timing_us.label, a.timing_us.correlate, a.timing_us.plan,
                     a.timing_us.total);
}

std::string overlay_path(const std::string& base, std::size_t index, std::size_t count) {
  if (count == 1) return base;
  const std::filesystem::path p(base);
  return (p.parent_path() / (p.stem().string() + "-" + std::to_string(index + 1) + p.extension().string())).string();
}

int run_analyze(const AnalyzeOptions& opt) {
  const Profile profile = load_profile(opt.config);
  plan::FrameAnalyzer analyzer(profile.vision, profile.camera, profile.plan);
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
  for (std::size_t n = 0; n < opt.images.size(); ++n) {
    const std::string& path = opt.images[n];
    const cv::Mat gray = read_gray_image(path);
    const core::GrayView view = vision::gray_view_of(gray);
    try {
      analyzer.prepare(gray.cols, gray.rows);
    } catch (const std::invalid_argument& e) {
      throw UsageError(path + ": " + e.what());
    }
    if (opt.select > analyzer.grid().region_count()) {
      throw UsageError(fmt::format("--select {}: the grid has only {} regions", opt.select, analyzer.grid().region_count()));
    }
    // Analyse twice and report the second timing: the first call on a new
    // size pays for page faults in freshly reserved buffers.
    analyzer.analyze(view, opt.select);
    const plan::FrameAnalysis& a = analyzer.analyze(view, opt.select);
    if (opt.json) {
      std::cout << to_json(path, gray, analyzer, a).dump() << "\n";
    } else {
      if (n > 0) std::cout << "\n";
      print_human(std::cout, path, gray, analyzer, a, profile);
    }
    if (!opt.overlay.empty()) {
      const std::string out_path = overlay_path(opt.overlay, n, opt.images.size());
      bool ok = false;
      try {
        ok = cv::imwrite(out_path, draw_overlay(gray, analyzer, a));
      } catch (const cv::Exception& e) {
        throw UsageError(out_path + ": cannot write overlay (" + e.msg + ")");
      }
      if (!ok) throw UsageError(out_path + ": cannot write overlay");
      if (!opt.json) std::cout << "overlay: " << out_path << "\n";
    }
  }
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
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
