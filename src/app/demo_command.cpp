// tgboa demo [--world FILE | --seed N] [--worlds K] [--transport direct|rtp|mavlink] [--out DIR] [--json]
// The closed loop: a world the camera sees, flown through the
// real pipeline. Wiring only: profile, world, outputs; the flight is
// demo::fly_world, the statistics and their JSON/text demo::WorldStats.

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "python_tools.hpp"
#include "stop_signals.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/demo/demo_runner.hpp"
#include "tgboa/demo/world_json.hpp"
#include "tgboa/demo/world_stats.hpp"
#include "tgboa/pipeline/run_summary.hpp"
#include "tgboa/sitl/mavlink_flight.hpp"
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
  int mavlink_port = 14540;
  bool json_summary = false;
  bool quiet = false;
  bool no_plots = false;
};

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

// What the statistics take of a flight (the latency histogram is borrowed from f).
demo::WorldResult world_result(const world::World& w, std::uint32_t seed, const demo::WorldFlight& f,
                               const demo::FlightOutcome& baseline) {
  demo::WorldResult r;
  r.world = w.name;
  r.seed = seed;
  r.obstacles = w.obstacles.size();
  r.goal_distance_m = (w.goal_m - w.start_m).norm();
  r.flight = f.outcome;
  r.baseline = baseline;
  r.replans = f.run.control.replans;
  r.escapes = f.run.control.escapes;
  r.time_limit_s = f.time_limit_s;
  r.latency = &f.run.telemetry.total;
  r.regions = f.regions;
  r.error = f.error;
  return r;
}

void write_json(const std::string& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write");
}

void plot_outputs(const std::string& dir, const std::string& title) {
  run_python_tool(tool_script("plot_world.py", "TGBOA_PLOT_WORLD_SCRIPT"),
                  {dir + "/world.json", dir + "/control.csv", dir + "/path.png", "--title", title}, "demo plot");
  run_python_tool(tool_script("plot_flight.py", "TGBOA_PLOT_SCRIPT"),
                  {dir + "/control.csv", dir + "/flight.png", "--title", title}, "demo plot");
}

// The flight through the transport the options name.
demo::WorldFlight fly(const Profile& profile, const DemoOptions& opt, const world::World& w,
                      const demo::FlightSettings& s) {
  if (opt.transport != "mavlink") return demo::fly_world(w, s);
  sitl::MavlinkFlightSettings m;
  m.link = profile.mavlink;
  m.autopilot = profile.sitl;
  m.rtp_port = opt.port;
  m.mavlink_port = opt.mavlink_port;
  return sitl::fly_world_mavlink(w, s, m);
}

int run_one(const Profile& profile, const DemoOptions& opt, const world::World& w, std::atomic<bool>& stop) {
  demo::FlightSettings s = make_settings(profile, opt, stop);
  s.pipeline.telemetry.progress = !opt.quiet && !opt.json_summary;
  if (!opt.out.empty()) {
    s.pipeline.telemetry.jsonl_path = opt.out + "/frames.jsonl";
    s.pipeline.telemetry.control_csv_path = opt.out + "/control.csv";
    s.video_path = opt.out + "/camera.mkv";
    write_json(opt.out + "/world.json", demo::world_json(w));
    std::ofstream(opt.out + "/world.yaml") << world::world_to_yaml(w);
  }
  if (s.pipeline.telemetry.progress) {
    std::fprintf(stderr, "tgboa demo: world %s, %zu obstacles, %s transport\n", w.name.c_str(), w.obstacles.size(),
                 opt.transport.c_str());
  }
  const demo::WorldFlight f = fly(profile, opt, w, s);
  const demo::FlightOutcome baseline = demo::fly_baseline(w, s);
  const demo::WorldResult result = world_result(w, 0, f, baseline);
  const json j = demo::world_result_json(result, opt.transport);
  if (!opt.out.empty()) {
    json full = j;
    full["pipeline"] = pipeline::summary_json(f.run);
    write_json(opt.out + "/summary.json", full);
    if (!opt.no_plots) plot_outputs(opt.out, w.name);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << demo::world_result_text(result);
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

int run_many(const Profile& profile, const DemoOptions& opt, std::atomic<bool>& stop) {
  const demo::FlightSettings s = make_settings(profile, opt, stop);
  demo::WorldStats stats(opt.seed, opt.transport);
  const bool bar = !opt.quiet;
  for (int i = 0; i < opt.worlds && !stop.load(); ++i) {
    const std::uint32_t seed = opt.seed + static_cast<std::uint32_t>(i);
    const world::World w = world::generate_world(profile.world, seed);
    const demo::WorldFlight f = fly(profile, opt, w, s);
    if (stop.load()) break;  // an interrupted flight is not a result
    const demo::FlightOutcome b = demo::fly_baseline(w, s);
    stats.add(world_result(w, seed, f, b));
    if (bar) {
      const int width = 30;
      const int filled = (i + 1) * width / opt.worlds;
      std::fprintf(stderr, "\r[%s%s] %d/%d worlds  success %d  collisions %d  (baseline success %d)",
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), i + 1, opt.worlds,
                   stats.successes(), stats.collisions(), stats.baseline_successes());
      std::fflush(stderr);
    }
  }
  if (bar) std::fprintf(stderr, "\n");
  const json j = stats.summary_json();
  if (!opt.out.empty()) {
    json full = j;
    full["flights"] = stats.flights_json();
    write_json(opt.out + "/worlds.json", full);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << stats.table_text();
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
                  "direct: in-process, lock-step, deterministic (default); rtp: x264 over RTP to 127.0.0.1, real time; "
                  "mavlink: the SITL autopilot streams RTP and is driven over MAVLink, real time")
      ->check(CLI::IsMember({"direct", "rtp", "mavlink"}));
  sub->add_option("--port", opt->port, "UDP port on 127.0.0.1 for the video of --transport rtp|mavlink (default 5600)")
      ->check(CLI::Range(1, 65535));
  sub->add_option("--mavlink-port", opt->mavlink_port,
                  "UDP port on 127.0.0.1 the SITL listens on for --transport mavlink (default 14540)")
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
