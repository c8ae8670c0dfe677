// tgboa demo [--world FILE | --seed N] [--worlds K] [--transport direct|rtp] [--out DIR] [--json]
// The closed loop of issue 5: a world the camera sees, flown through the
// real pipeline. Wiring only: profile, world, outputs, table; the flight is
// demo::fly_world.

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "commands.hpp"
#include "python_tools.hpp"
#include "stop_signals.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/demo/demo_runner.hpp"
#include "tgboa/pipeline/run_summary.hpp"
#include "tgboa/sources/video_frame_source.hpp"
#include "tgboa/world/world_file.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::app {

namespace {

using nlohmann::json;

struct DemoOptions {
  std::string world_file;
  std::uint32_t seed = 1;
  int worlds = 0;
  std::string transport = "direct";
  std::string out;
  std::string config;
  int port = 5600;
  bool json_summary = false;
  bool quiet = false;
  bool no_plots = false;
};

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json world_json(const world::World& w) {
  json obstacles = json::array();
  for (const auto& o : w.obstacles) {
    switch (o.shape) {
      case world::Obstacle::Shape::kBox:
        obstacles.push_back({{"shape", "box"}, {"center", vec(o.center_m)}, {"half_extents", vec(o.half_extents_m)}});
        break;
      case world::Obstacle::Shape::kPole:
        obstacles.push_back(
            {{"shape", "pole"}, {"center", vec(o.center_m)}, {"radius", o.radius_m}, {"height", o.height_m}});
        break;
      case world::Obstacle::Shape::kSphere:
        obstacles.push_back({{"shape", "sphere"}, {"center", vec(o.center_m)}, {"radius", o.radius_m}});
        break;
    }
  }
  return {{"name", w.name}, {"start", vec(w.start_m)}, {"goal", vec(w.goal_m)}, {"obstacles", obstacles}};
}

json nullable(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json latency_json(const core::LatencyHistogram& h) {
  return {{"p50", h.percentile_us(0.5)},   {"p90", h.percentile_us(0.9)}, {"p99", h.percentile_us(0.99)},
          {"p99_9", h.percentile_us(0.999)}, {"max", h.max_us()},         {"frames", h.count()}};
}

json outcome_json(const demo::FlightOutcome& o) {
  return {{"success", o.success()},
          {"reached", o.reached},
          {"collided", o.collided},
          {"timed_out", o.timed_out},
          {"diverged", o.diverged},
          {"end", o.end_reason()},
          {"time_to_goal_s", nullable(o.time_to_goal_s)},
          {"flight_time_s", o.flight_time_s},
          {"min_clearance_m", nullable(o.min_clearance_m)},
          {"path_length_m", o.path_length_m},
          {"final_distance_m", o.final_distance_m},
          {"final_position_m", vec(o.final_position_m)}};
}

demo::FlightSettings make_settings(const Profile& profile, const DemoOptions& opt, const std::atomic<bool>& stop) {
  demo::FlightSettings s;
  s.pipeline = pipeline_config(profile, /*lock_step=*/true);
  s.pipeline.telemetry.progress = false;
  s.render = profile.render;
  s.demo = profile.demo;
  s.transport = opt.transport == "rtp" ? demo::Transport::kRtp : demo::Transport::kDirect;
  s.interrupt = &stop;
  s.sender.port = opt.port;
  s.sender.host = "127.0.0.1";
  s.sender.codec = ingest::Codec::kH264;
  ingest::IngestParams in = profile.ingest;
  in.bind_address = "127.0.0.1";
  in.codec = ingest::Codec::kH264;
  const int port = opt.port;
  s.make_rtp_source = [in, port] {
    return std::make_unique<sources::VideoFrameSource>(ingest::VideoSource::open_rtp(port, in), true, 1);
  };
  return s;
}

void write_json(const std::string& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write");
}

std::string text_summary(const world::World& w, const demo::WorldFlight& f) {
  const demo::FlightOutcome& o = f.outcome;
  const core::LatencyHistogram& total = f.run.telemetry.total;
  std::string s = fmt::format("world {}: {} obstacles, goal {:.1f} m ahead\n", w.name, w.obstacles.size(),
                              (w.goal_m - w.start_m).norm());
  s += fmt::format("flight: {} ({}), {} collision{}, min clearance {:.2f} m, ", o.success() ? "SUCCESS" : "FAILED",
                   o.end_reason(), o.collided ? 1 : 0, o.collided ? "" : "s", o.min_clearance_m);
  s += std::isfinite(o.time_to_goal_s) ? fmt::format("time to goal {:.1f} s", o.time_to_goal_s)
                                       : fmt::format("flew {:.1f} s, {:.1f} m short", o.flight_time_s,
                                                     o.final_distance_m);
  s += fmt::format(", path {:.1f} m, {} replans, {} escape climbs\n", o.path_length_m, f.run.control.replans,
                   f.run.control.escapes);
  s += fmt::format("latency (arrival -> plan): p50 {:.0f} us  p99 {:.0f} us  p99.9 {:.0f} us  max {:.0f} us over {} "
                   "frames (paper: 26-30 ms per frame)\n",
                   total.percentile_us(0.5), total.percentile_us(0.99), total.percentile_us(0.999), total.max_us(),
                   total.count());
  return s;
}

void plot_outputs(const std::string& dir, const std::string& title) {
  run_python_tool(tool_script("plot_world.py", "TGBOA_PLOT_WORLD_SCRIPT"),
                  {dir + "/world.json", dir + "/control.csv", dir + "/path.png", "--title", title}, "demo plot");
  run_python_tool(tool_script("plot_flight.py", "TGBOA_PLOT_SCRIPT"),
                  {dir + "/control.csv", dir + "/flight.png", "--title", title}, "demo plot");
}

int run_one(const Profile& profile, const DemoOptions& opt, const world::World& w, std::atomic<bool>& stop) {
  demo::FlightSettings s = make_settings(profile, opt, stop);
  s.pipeline.telemetry.progress = !opt.quiet && !opt.json_summary;
  if (!opt.out.empty()) {
    s.pipeline.telemetry.jsonl_path = opt.out + "/frames.jsonl";
    s.pipeline.telemetry.control_csv_path = opt.out + "/control.csv";
    s.video_path = opt.out + "/camera.mkv";
    write_json(opt.out + "/world.json", world_json(w));
    std::ofstream(opt.out + "/world.yaml") << world::world_to_yaml(w);
  }
  if (s.pipeline.telemetry.progress) {
    std::fprintf(stderr, "tgboa demo: world %s, %zu obstacles, %s transport\n", w.name.c_str(), w.obstacles.size(),
                 opt.transport.c_str());
  }
  const demo::WorldFlight f = demo::fly_world(w, s);
  const demo::FlightOutcome baseline = demo::fly_baseline(w, s);
  json j = {{"world", w.name},
            {"transport", opt.transport},
            {"obstacles", w.obstacles.size()},
            {"flight", outcome_json(f.outcome)},
            {"replans", f.run.control.replans},
            {"escapes", f.run.control.escapes},
            {"latency_us", latency_json(f.run.telemetry.total)},
            {"baseline", outcome_json(baseline)},
            {"time_limit_s", f.time_limit_s},
            {"worlds", 1},
            {"success_rate", f.outcome.success() ? 1.0 : 0.0},
            {"collision_rate", f.outcome.collided ? 1.0 : 0.0},
            {"baseline_success_rate", baseline.success() ? 1.0 : 0.0},
            {"median_time_to_goal_s", nullable(f.outcome.time_to_goal_s)}};
  if (!f.error.empty()) j["error"] = f.error;
  if (!opt.out.empty()) {
    json full = j;
    full["pipeline"] = pipeline::summary_json(f.run);
    write_json(opt.out + "/summary.json", full);
    if (!opt.no_plots) plot_outputs(opt.out, w.name);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << text_summary(w, f);
    std::cout << fmt::format("baseline (straight at the goal, no avoidance): {} ({})\n",
                             baseline.success() ? "success" : "failed", baseline.end_reason());
    if (!opt.out.empty()) {
      std::cout << "outputs in " << opt.out
                << ": path.png (top and side view), flight.png (Figure 7 style), camera.mkv (annotated camera view), "
                   "frames.jsonl, control.csv, summary.json, world.yaml\n";
    }
  }
  std::cout.flush();
  if (!f.error.empty()) {
    std::fprintf(stderr, "tgboa demo: %s\n", f.error.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int run_many(const Profile& profile, const DemoOptions& opt, std::atomic<bool>& stop) {
  const demo::FlightSettings s = make_settings(profile, opt, stop);
  core::LatencyHistogram latency;
  int successes = 0, collisions = 0, baseline_successes = 0, baseline_collisions = 0, done = 0;
  std::vector<double> times, baseline_times;
  json flights = json::array();
  const bool bar = !opt.quiet;
  for (int i = 0; i < opt.worlds && !stop.load(); ++i) {
    const std::uint32_t seed = opt.seed + static_cast<std::uint32_t>(i);
    const world::World w = world::generate_world(profile.world, seed);
    const demo::WorldFlight f = demo::fly_world(w, s);
    if (stop.load()) break;  // an interrupted flight is not a result
    const demo::FlightOutcome b = demo::fly_baseline(w, s);
    ++done;
    successes += f.outcome.success() ? 1 : 0;
    collisions += f.outcome.collided ? 1 : 0;
    baseline_successes += b.success() ? 1 : 0;
    baseline_collisions += b.collided ? 1 : 0;
    if (f.outcome.success()) times.push_back(f.outcome.time_to_goal_s);
    if (b.success()) baseline_times.push_back(b.time_to_goal_s);
    latency.merge(f.run.telemetry.total);
    flights.push_back({{"seed", seed},
                       {"obstacles", w.obstacles.size()},
                       {"flight", outcome_json(f.outcome)},
                       {"replans", f.run.control.replans},
                       {"escapes", f.run.control.escapes},
                       {"latency_p99_us", f.run.telemetry.total.percentile_us(0.99)},
                       {"baseline", outcome_json(b)}});
    if (!f.error.empty()) flights.back()["error"] = f.error;
    if (bar) {
      const int width = 30;
      const int filled = (i + 1) * width / opt.worlds;
      std::fprintf(stderr, "\r[%s%s] %d/%d worlds  success %d  collisions %d  (baseline success %d)",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), i + 1, opt.worlds, successes,
                   collisions, baseline_successes);
      std::fflush(stderr);
    }
  }
  if (bar) std::fprintf(stderr, "\n");
  const double n = std::max(1, done);
  json j = {{"worlds", done},
            {"seeds", {opt.seed, opt.seed + static_cast<std::uint32_t>(std::max(done, 1) - 1)}},
            {"transport", opt.transport},
            {"success_rate", successes / n},
            {"collision_rate", collisions / n},
            {"baseline_success_rate", baseline_successes / n},
            {"baseline_collision_rate", baseline_collisions / n},
            {"median_time_to_goal_s", nullable(median(times))},
            {"baseline_median_time_to_goal_s", nullable(median(baseline_times))},
            {"latency_us", latency_json(latency)}};
  if (!opt.out.empty()) {
    json full = j;
    full["flights"] = flights;
    write_json(opt.out + "/worlds.json", full);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << fmt::format("{} worlds (seeds {}..{}), {} transport\n", done, opt.seed,
                             opt.seed + static_cast<std::uint32_t>(std::max(done, 1) - 1), opt.transport);
    std::cout << fmt::format("{:<28} {:>12} {:>12}\n", "", "tgboa", "baseline");
    std::cout << fmt::format("{:<28} {:>11.1f}% {:>11.1f}%\n", "success rate", 100.0 * successes / n,
                             100.0 * baseline_successes / n);
    std::cout << fmt::format("{:<28} {:>11.1f}% {:>11.1f}%\n", "collision rate", 100.0 * collisions / n,
                             100.0 * baseline_collisions / n);
    std::cout << fmt::format("{:<28} {:>12.1f} {:>12.1f}\n", "median time to goal [s]", median(times),
                             median(baseline_times));
    std::cout << fmt::format("{:<28} {:>12.0f} {:>12}\n", "latency p99 [us]", latency.percentile_us(0.99), "-");
    std::cout << fmt::format("latency over {} frames: p50 {:.0f} us, p99.9 {:.0f} us, max {:.0f} us (paper: 26-30 ms)\n",
                             latency.count(), latency.percentile_us(0.5), latency.percentile_us(0.999),
                             latency.max_us());
  }
  std::cout.flush();
  return kExitOk;
}

}  // namespace

void add_demo_command(CLI::App& app, CommandRegistry& registry) {
  auto opt = std::make_shared<DemoOptions>();
  CLI::App* sub = app.add_subcommand(
      "demo", "Closed-loop flight: a simulated world rendered from the drone's pose, flown through the pipeline");
  auto* world_opt = sub->add_option("--world", opt->world_file, "World file (YAML, docs/world.md)");
  auto* seed_opt = sub->add_option("--seed", opt->seed, "Seed of the generated world (default 1; with --worlds the first)");
  world_opt->excludes(seed_opt);
  auto* worlds_opt =
      sub->add_option("--worlds", opt->worlds, "Fly K generated worlds (seeds N, N+1, ...) and print a table")
          ->check(CLI::Range(1, 100000));
  worlds_opt->excludes(world_opt);
  sub->add_option("--transport", opt->transport,
                  "direct: in-process, lock-step, deterministic (default); rtp: x264 over RTP to 127.0.0.1, real time")
      ->check(CLI::IsMember({"direct", "rtp"}));
  sub->add_option("--port", opt->port, "UDP port on 127.0.0.1 for --transport rtp (default 5600)")
      ->check(CLI::Range(1, 65535));
  sub->add_option("--out", opt->out, "Write JSONL, CSV, plots, camera video and summary into this directory");
  sub->add_option("--config", opt->config, "YAML profile read on top of the demo's (pipelines/demo.yaml)");
  sub->add_flag("--json", opt->json_summary, "Print the summary as one JSON object on stdout");
  sub->add_flag("--quiet", opt->quiet, "No progress output");
  sub->add_flag("--no-plots", opt->no_plots, "With --out: skip the pictures (no Python needed)");
  registry.add(sub, [opt] {
    StopSignals::block();
    const Profile profile = load_demo_profile(opt->config);
    if (!opt->out.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(opt->out, ec);
      if (ec || !std::filesystem::is_directory(opt->out)) {
        throw UsageError("--out: cannot create directory " + opt->out);
      }
    }
    std::atomic<bool> stop{false};
    StopSignals signals([&stop] { stop.store(true); }, 0.0);
    if (opt->worlds > 0) return run_many(profile, *opt, stop);
    const world::World w =
        opt->world_file.empty() ? world::generate_world(profile.world, opt->seed) : world::load_world(opt->world_file);
    return run_one(profile, *opt, w, stop);
  });
}

}  // namespace tgboa::app
