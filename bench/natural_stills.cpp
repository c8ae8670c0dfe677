// natural_stills [--config FILE] [--worlds N] [--seed S] [--frames-per-world K] [--style natural|flat]
//                [--figure OUT.png]
//
// How well a profile's vision sees natural scenes, on still frames: K views
// along the straight line from start to goal of N seeded worlds, rendered by
// the world camera in the natural style (whatever the profile's render.style;
// --style flat renders the profile's flat silhouettes instead, as for the
// low-contrast case of docs/robustness.md),
// each decided by the profile's vision chain (binarize, label, correlate) and
// scored region by region against the camera's truth mask put through the
// same labeller and correlator (minimum area, margin, tolerance), as
// `tgboa demo` scores its flights. Prints blocked-region recall and
// precision, and the chain's median time and heap allocations per frame.
// The profile is read on top of the demo's, as `tgboa demo --config` reads it.
// --figure writes the first three frames the profile got wrong, annotated:
// each region outlined green (rightly free), grey (rightly blocked), red
// (blocked, but the truth is free: a false blockage) or yellow (free, but an
// obstacle is there: a miss), the truth's obstacle outlines in blue.
// A quality measure, not a benchmark of record: the time is one core of
// whatever machine runs it.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "tgboa/app/profile.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/prefilter.hpp"
#include "tgboa/vision/region_grid.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world_camera.hpp"
#include "tgboa/world/world_generator.hpp"

namespace {

using namespace tgboa;

struct Options {
  std::string config;
  int worlds = 30;
  std::uint32_t seed = 5000;
  int frames_per_world = 6;
  world::RenderStyle style = world::RenderStyle::kNatural;
  std::string figure;
};

int parse_int(const char* flag, const char* value, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (end == value || *end != '\0' || v < lo || v > hi) {
    std::fprintf(stderr, "natural_stills: %s: expected an integer in [%d, %d], got '%s'\n", flag, lo, hi, value);
    std::exit(2);
  }
  return static_cast<int>(v);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr,
                   "natural_stills: %s: missing value (options: --config --worlds --seed --frames-per-world --style "
                   "--figure)\n",
                   a.c_str());
      std::exit(2);
    }
    const char* v = argv[++i];
    if (a == "--config") {
      o.config = v;
    } else if (a == "--worlds") {
      o.worlds = parse_int("--worlds", v, 1, 100000);
    } else if (a == "--seed") {
      o.seed = static_cast<std::uint32_t>(parse_int("--seed", v, 0, 1 << 30));
    } else if (a == "--style") {
      // The names render.style takes in a profile (world::kRenderStyleChoices).
      bool known = false;
      for (const auto& c : world::kRenderStyleChoices) {
        if (c.name == v) {
          o.style = c.value;
          known = true;
        }
      }
      if (!known) {
        std::fprintf(stderr, "natural_stills: --style: expected natural or flat, got '%s'\n", v);
        std::exit(2);
      }
    } else if (a == "--figure") {
      o.figure = v;
    } else if (a == "--frames-per-world") {
      o.frames_per_world = parse_int("--frames-per-world", v, 1, 1000);
    } else {
      std::fprintf(stderr, "natural_stills: unknown option %s\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

struct Score {
  long true_blocked = 0, false_blocked = 0, missed = 0, true_free = 0;
  void add(const vision::Occupancy& decided, const vision::Occupancy& truth) {
    for (int i = 0; i < decided.region_count; ++i) {
      const bool df = decided.is_free(i);
      const bool tf = truth.is_free(i);
      true_blocked += (!df && !tf) ? 1 : 0;
      false_blocked += (!df && tf) ? 1 : 0;
      missed += (df && !tf) ? 1 : 0;
      true_free += (df && tf) ? 1 : 0;
    }
  }
};

// The frame in colour with every region outlined by how it was decided.
cv::Mat annotated(const cv::Mat& gray, const cv::Mat& truth_mask, const vision::RegionGrid& grid,
                  const vision::Occupancy& decided, const vision::Occupancy& truth) {
  cv::Mat out;
  cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(truth_mask.clone(), outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(out, outlines, -1, cv::Scalar(255, 80, 0), 2);
  for (int i = 0; i < grid.region_count(); ++i) {
    const bool df = decided.is_free(i);
    const bool tf = truth.is_free(i);
    const cv::Scalar colour = df && tf     ? cv::Scalar(0, 200, 0)
                              : !df && !tf ? cv::Scalar(160, 160, 160)
                              : !df        ? cv::Scalar(0, 0, 255)
                                           : cv::Scalar(0, 230, 255);
    const auto& r = grid.region(i).rect;
    const int inset = 3 + 2 * (i % 3);  // nested regions (R1 in the ring) stay apart
    cv::rectangle(out, cv::Rect(r.x_px + inset, r.y_px + inset, r.width_px - 2 * inset, r.height_px - 2 * inset),
                  colour, (df != tf) ? 3 : 1);
    cv::putText(out, "R" + std::to_string(grid.region(i).id), cv::Point(r.x_px + inset + 4, r.y_px + inset + 18),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  app::Profile p = app::load_demo_profile(o.config);
  world::RenderParams render = p.render;
  render.style = o.style;
  constexpr int kW = 640;
  constexpr int kH = 480;
  const vision::RegionGrid grid(kW, kH, p.vision.grid_rows, p.vision.grid_cols);
  vision::Binarizer binarizer(p.vision, p.camera.cy_px);
  vision::ComponentLabeller labeller(kW, kH);
  core::ImageBuffer filtered(kW, kH);
  vision::RegionCorrelator correlator(p.vision);
  correlator.reserve(kW, kH);
  vision::ComponentLabeller truth_labeller(kW, kH);
  vision::RegionCorrelator truth_correlator(p.vision);
  truth_correlator.reserve(kW, kH);
  Score score;
  std::vector<double> chain_us;
  std::vector<double> warm_us;
  std::uint64_t allocations = 0;
  cv::Mat gray;
  std::vector<cv::Mat> figure_frames;
  for (int w = 0; w < o.worlds; ++w) {
    const world::World world = world::generate_world(p.world, o.seed + static_cast<std::uint32_t>(w));
    world::WorldCamera camera(p.camera, kW, kH, render, o.seed + static_cast<std::uint32_t>(w));
    const Eigen::Vector3d along = world.goal_m - world.start_m;
    const double yaw_rad = std::atan2(along.y(), along.x());
    for (int k = 0; k < o.frames_per_world; ++k) {
      const Eigen::Vector3d at = world.start_m + (static_cast<double>(k) / o.frames_per_world) * along;
      camera.render(world, at, yaw_rad, static_cast<std::uint64_t>(k), gray);
      vision::Occupancy truth;
      truth_correlator.process(truth_labeller.process(vision::gray_view_of(camera.truth_mask())), grid, truth);
      vision::Occupancy decided;
      const std::uint64_t allocs_before = bench::allocation_count();
      const auto t0 = std::chrono::steady_clock::now();
      const core::GrayView seen = vision::prefiltered(p.vision.prefilter, vision::gray_view_of(gray), filtered);
      const vision::BinarizeDecision d = binarizer.decide(seen);
      correlator.process(labeller.process(seen, d), grid, decided);
      const auto t1 = std::chrono::steady_clock::now();
      allocations += bench::allocation_count() - allocs_before;
      chain_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      // Again with the frame in cache (the render above evicts the chain's
      // tables and buffers; a decoder's frame would not): the best of three.
      double best_us = 1e300;
      for (int r = 0; r < 3; ++r) {
        vision::Occupancy again;
        const auto a0 = std::chrono::steady_clock::now();
        const core::GrayView seen2 = vision::prefiltered(p.vision.prefilter, vision::gray_view_of(gray), filtered);
        const vision::BinarizeDecision d2 = binarizer.decide(seen2);
        correlator.process(labeller.process(seen2, d2), grid, again);
        const auto a1 = std::chrono::steady_clock::now();
        best_us = std::min(best_us, std::chrono::duration<double, std::micro>(a1 - a0).count());
      }
      warm_us.push_back(best_us);
      score.add(decided, truth);
      if (!o.figure.empty() && figure_frames.size() < 3) {
        bool wrong = false;
        for (int i = 0; i < decided.region_count; ++i) wrong = wrong || decided.is_free(i) != truth.is_free(i);
        if (wrong) {
          cv::Mat a = annotated(gray, camera.truth_mask(), grid, decided, truth);
          cv::putText(a, "seed " + std::to_string(o.seed + static_cast<std::uint32_t>(w)) + ", view " +
                             std::to_string(k) + "/" + std::to_string(o.frames_per_world),
                      cv::Point(8, kH - 10), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
          figure_frames.push_back(a);
        }
      }
    }
  }
  std::sort(chain_us.begin(), chain_us.end());
  std::sort(warm_us.begin(), warm_us.end());
  const auto ratio = [](long a, long b) { return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : 1.0; };
  std::printf("profile %s: %d worlds from seed %u, %zu %s frames at %dx%d\n",
              o.config.empty() ? "demo" : o.config.c_str(), o.worlds, o.seed, chain_us.size(),
              o.style == world::RenderStyle::kNatural ? "natural" : "flat", kW, kH);
  std::printf("blocked regions: recall %.3f, precision %.3f (true blocked %ld, false blocked %ld, missed %ld, "
              "true free %ld)\n",
              ratio(score.true_blocked, score.true_blocked + score.missed),
              ratio(score.true_blocked, score.true_blocked + score.false_blocked), score.true_blocked,
              score.false_blocked, score.missed, score.true_free);
  std::printf("vision chain: median %.1f us per frame just after its render, %.1f us in cache (best of 3); %.2f heap "
              "allocations per frame\n",
              chain_us[chain_us.size() / 2], warm_us[warm_us.size() / 2],
              static_cast<double>(allocations) / static_cast<double>(chain_us.size()));
  if (!o.figure.empty()) {
    if (figure_frames.empty()) {
      std::printf("no frame was wrong: no figure written\n");
    } else {
      cv::Mat strip;
      cv::hconcat(figure_frames, strip);
      cv::resize(strip, strip, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
      if (!cv::imwrite(o.figure, strip)) throw std::runtime_error(o.figure + ": cannot write");
      std::printf("figure: %s (%zu frames)\n", o.figure.c_str(), figure_frames.size());
    }
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "natural_stills: %s\n", e.what());
  return 1;
}
