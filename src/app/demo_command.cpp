// tgboa demo [--world FILE | --seed N] [--worlds K] [--transport direct|rtp|mavlink] [--out DIR] [--json]
//            [--sweep KEY=V1,V2,... [--profile FILE]... [--shard I/N]]
// tgboa demo-merge --out DIR SHARD.json...
// The closed loop: a world the camera sees, flown through the
// real pipeline. Wiring only: profile, world, outputs; the flight is
// demo::fly_world, the statistics and their JSON/text demo::WorldStats, the
// sweep's grid, records, shards and merge demo::SweepSpec and sweep.hpp.
// What is here of the sweep is what needs the Profile: the settings of each
// cell applied through the params layer, and the flights.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "json_file.hpp"
#include "python_tools.hpp"
#include "stop_signals.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/core/param_docs.hpp"
#include "tgboa/core/yaml_params.hpp"
#include "tgboa/demo/demo_runner.hpp"
#include "tgboa/demo/sweep.hpp"
#include "tgboa/demo/sweep_heatmap.hpp"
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
  std::vector<std::string> sweep;     // KEY=V1,V2,... per axis
  std::vector<std::string> profiles;  // YAML files compared in the sweep
  std::string shard;                  // I/N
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
  demo::WorldFlight f = sitl::fly_world_mavlink(w, s, m);
  // fly_world notes this for its transports; the SITL's flight is judged on its side.
  f.outcome.held_at_end = demo::holding_for_lack_of_free_region(f.run.control.final_mode);
  return f;
}

void progress_bar(std::size_t done, std::size_t total, const char* what, int successes, int collisions,
                  int baseline_successes) {
  const int width = 30;
  const auto filled = static_cast<int>(done * width / std::max<std::size_t>(total, 1));
  std::fprintf(stderr, "\r[%s%s] %zu/%zu %s  success %d  collisions %d  (baseline success %d)",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total, what, successes,
               collisions, baseline_successes);
  std::fflush(stderr);
}

int run_one(const Profile& profile, const DemoOptions& opt, const world::World& w, std::atomic<bool>& stop) {
  demo::FlightSettings s = make_settings(profile, opt, stop);
  s.pipeline.telemetry.progress = !opt.quiet && !opt.json_summary;
  if (!opt.out.empty()) {
    s.pipeline.telemetry.jsonl_path = opt.out + "/frames.jsonl";
    s.pipeline.telemetry.control_csv_path = opt.out + "/control.csv";
    s.video_path = opt.out + "/camera.mkv";
    write_json_file(opt.out + "/world.json", demo::world_json(w));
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
    write_json_file(opt.out + "/summary.json", full);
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
      progress_bar(static_cast<std::size_t>(i + 1), static_cast<std::size_t>(opt.worlds), "worlds", stats.successes(),
                   stats.collisions(), stats.baseline_successes());
    }
  }
  if (bar) std::fprintf(stderr, "\n");
  const json j = stats.summary_json();
  if (!opt.out.empty()) {
    json full = j;
    full["flights"] = stats.flights_json();
    write_json_file(opt.out + "/worlds.json", full);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << stats.table_text();
  }
  std::cout.flush();
  return kExitOk;
}

void make_out_dir(const std::string& out) {
  if (out.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out)) throw UsageError("--out: cannot create directory " + out);
}

// ---- The sweep (docs/demo.md, "Sweeps").

// KEY=VALUE into a profile through the params layer, as if the YAML of
// --config said it: ranges, choices and unknown keys give its one-line
// error naming the key. The caller validates the profile once all are in.
void apply_setting(Profile& profile, const std::string& key, const std::string& value) {
  YAML::Node node(value);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node map(YAML::NodeType::Map);
    map[*it] = node;
    node.reset(map);  // rebind, not assign: yaml-cpp's operator= would write through
  }
  try {
    core::YamlParamReader reader(node, "");
    profile.visit(reader);
    reader.finish();
  } catch (const core::ConfigError& e) {
    throw core::ConfigError("", std::string("--sweep ") + key + "=" + value + ": " + e.what());
  }
}

nlohmann::json setting_value(const Profile& profile, const std::string& key) {
  std::string pointer = "/" + key;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  return core::params_to_json(profile).at(nlohmann::json::json_pointer(pointer));
}

// The spec and the profile of every (profile, cell), all checked before anything flies.
struct SweepPlan {
  demo::SweepSpec spec;
  std::vector<std::vector<Profile>> cells;  // [profile][cell]
};

SweepPlan plan_sweep(const DemoOptions& opt) {
  SweepPlan plan;
  demo::SweepSpec& spec = plan.spec;
  for (const std::string& arg : opt.sweep) spec.axes.push_back(demo::parse_sweep_axis(arg));
  std::vector<Profile> bases;
  if (opt.profiles.empty()) {
    bases.push_back(load_demo_profile(opt.config));
    spec.profiles.push_back({"demo", {}});
  } else {
    for (const std::string& path : opt.profiles) {
      bases.push_back(load_demo_profile(path));
      spec.profiles.push_back({std::filesystem::path(path).stem().string(), {}});
    }
  }
  const nlohmann::json reference = core::params_to_json(demo_profile());
  for (std::size_t p = 0; p < bases.size(); ++p) {
    spec.profiles[p].changed = demo::changed_settings(core::params_to_json(bases[p]), reference);
  }
  spec.first_seed = opt.seed;
  spec.worlds_per_cell = std::max(1, opt.worlds);
  spec.validate();
  // Two spellings of one value (8 and 8.0) would fly the same cell twice.
  for (const demo::SweepAxis& axis : spec.axes) {
    std::vector<nlohmann::json> effective;
    for (const std::string& v : axis.values) {
      Profile q = bases.front();
      apply_setting(q, axis.key, v);
      effective.push_back(setting_value(q, axis.key));
      for (std::size_t i = 0; i + 1 < effective.size(); ++i) {
        if (effective[i] == effective.back()) {
          throw UsageError("--sweep " + axis.key + ": " + axis.values[i] + " and " + v + " are the same setting");
        }
      }
    }
  }
  plan.cells.resize(bases.size());
  for (std::size_t p = 0; p < bases.size(); ++p) {
    for (std::size_t c = 0; c < spec.cell_count(); ++c) {
      Profile q = bases[p];
      const std::vector<std::string> values = spec.cell_values(c);
      for (std::size_t a = 0; a < spec.axes.size(); ++a) apply_setting(q, spec.axes[a].key, values[a]);
      try {
        q.validate();
      } catch (const core::ConfigError& e) {
        std::string cell;
        for (std::size_t a = 0; a < spec.axes.size(); ++a) cell += (a > 0 ? " " : "") + spec.axes[a].key + "=" + values[a];
        throw core::ConfigError("", "--sweep cell " + cell + " of profile " + spec.profiles[p].name + ": " + e.what());
      }
      plan.cells[p].push_back(std::move(q));
    }
  }
  return plan;
}

// sweep.json, the heat maps and the table (or --json: the document) of a
// complete sweep, flown here or merged from shards.
int report_sweep(const nlohmann::json& sweep, const std::string& out, bool no_plots, bool json_summary) {
  std::vector<std::string> written;
  if (!out.empty()) {
    demo::write_json_file(out + "/sweep.json", sweep);
    written.push_back("sweep.json");
    if (!no_plots) {
      for (const std::string& path : demo::write_sweep_heatmaps(sweep, out)) {
        written.push_back(std::filesystem::path(path).filename().string());
      }
    }
  }
  if (json_summary) {
    std::cout << sweep.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else {
    std::cout << demo::sweep_table_text(sweep);
    if (!written.empty()) {
      std::string list;
      for (const std::string& w : written) list += (list.empty() ? "" : ", ") + w;
      std::cout << "outputs in " << out << ": " << list << "\n";
    }
  }
  std::cout.flush();
  return kExitOk;
}

int run_sweep(const DemoOptions& opt, std::atomic<bool>& stop) {
  if (opt.transport != "direct") {
    throw UsageError("--sweep: the direct transport only (lock-step: deterministic flights, frames matched to their "
                     "truth), not --transport " + opt.transport);
  }
  std::optional<demo::Shard> shard;
  if (!opt.shard.empty()) shard = demo::parse_shard(opt.shard);
  if (shard && opt.out.empty()) throw UsageError("--shard: needs --out DIR (it writes DIR/sweep-shard-I-of-N.json)");
  const SweepPlan plan = plan_sweep(opt);
  const demo::SweepSpec& spec = plan.spec;
  make_out_dir(opt.out);
  const std::size_t total = spec.flight_count();
  std::vector<std::size_t> indices = shard ? demo::shard_flights(total, *shard) : demo::shard_flights(total, {0, 1});
  std::vector<nlohmann::json> records;
  records.reserve(indices.size());
  const bool bar = !opt.quiet;
  int successes = 0, collisions = 0, baseline_successes = 0;
  for (std::size_t k = 0; k < indices.size() && !stop.load(); ++k) {
    const demo::FlightKey key = spec.flight(indices[k]);
    const Profile& profile = plan.cells[key.profile][key.cell];
    const demo::FlightSettings s = make_settings(profile, opt, stop);
    const world::World w = world::generate_world(profile.world, key.seed);
    const demo::WorldFlight f = demo::fly_world(w, s);
    if (stop.load()) break;  // an interrupted flight is not a result
    const demo::FlightOutcome b = demo::fly_baseline(w, s);
    records.push_back(demo::flight_record_json(spec, indices[k], world_result(w, key.seed, f, b)));
    successes += f.outcome.success() ? 1 : 0;
    collisions += f.outcome.collided ? 1 : 0;
    baseline_successes += b.success() ? 1 : 0;
    if (bar) progress_bar(k + 1, indices.size(), "flights", successes, collisions, baseline_successes);
  }
  if (bar) std::fprintf(stderr, "\n");
  if (records.size() < indices.size()) {
    std::fprintf(stderr, "tgboa demo: interrupted after %zu of %zu flights: nothing written\n", records.size(),
                 indices.size());
    return kExitFailure;
  }
  if (shard) {
    const std::string path = opt.out + "/" + demo::shard_file_name(*shard);
    demo::write_json_file(path, demo::shard_json(spec, *shard, std::move(records)));
    std::cout << "shard " << shard->index << "/" << shard->count << ": " << indices.size() << " of the sweep's "
              << total << " flights in " << path << " (tgboa demo-merge --out DIR SHARD.json... merges them)\n";
    std::cout.flush();
    return kExitOk;
  }
  return report_sweep(demo::sweep_json(spec, std::move(records)), opt.out, opt.no_plots, opt.json_summary);
}

void add_demo_merge_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    std::vector<std::string> shards;
    std::string out;
    bool json_summary = false;
    bool no_plots = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "demo-merge",
      "Merge the shard files of `tgboa demo --sweep ... --shard I/N` into sweep.json, the table and the heat maps");
  sub->add_option("shards", opt->shards, "The shard files (DIR/sweep-shard-I-of-N.json), every shard once")
      ->required();
  sub->add_option("--out", opt->out, "Write sweep.json and heatmap-<profile>.png into this directory")->required();
  sub->add_flag("--json", opt->json_summary, "Print sweep.json's document on stdout instead of the table");
  sub->add_flag("--no-plots", opt->no_plots, "Skip the heat maps");
  registry.add(sub, [opt] {
    nlohmann::json sweep;
    try {
      std::vector<demo::ShardFile> files;
      for (const std::string& path : opt->shards) files.push_back(demo::read_shard_file(path));
      sweep = demo::merge_shards(files);
    } catch (const demo::SweepInputError& e) {
      throw UsageError(std::string("demo-merge: ") + e.what());
    }
    make_out_dir(opt->out);
    return report_sweep(sweep, opt->out, opt->no_plots, opt->json_summary);
  });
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
  auto* config_opt =
      sub->add_option("--config", opt->config, "YAML profile read on top of the demo's (pipelines/demo.yaml)");
  sub->add_flag("--json", opt->json_summary, "Print the summary as one JSON object on stdout");
  sub->add_flag("--quiet", opt->quiet, "No progress output");
  sub->add_flag("--no-plots", opt->no_plots, "With --out: skip the pictures (no Python needed)");
  auto* sweep_opt = sub->add_option("--sweep", opt->sweep,
                                    "KEY=V1,V2,...: fly the grid of these values of a profile setting (repeat for up "
                                    "to 3 keys: their cartesian product), --worlds K worlds per cell (default 1)");
  sweep_opt->excludes(world_opt);
  auto* profile_opt = sub->add_option("--profile", opt->profiles,
                                      "With --sweep: a YAML profile read on top of the demo's, compared with the "
                                      "others (repeatable; named by its file stem)");
  profile_opt->needs(sweep_opt);
  profile_opt->excludes(config_opt);
  sub->add_option("--shard", opt->shard,
                  "With --sweep and --out: fly shard I of N (the flights whose index % N == I) into "
                  "DIR/sweep-shard-I-of-N.json, for tgboa demo-merge")
      ->needs(sweep_opt);
  registry.add(sub, [opt] {
    StopSignals::block();
    if (!opt->sweep.empty()) {
      std::atomic<bool> stop{false};
      StopSignals signals([&stop] { stop.store(true); }, 0.0);
      try {
        return run_sweep(*opt, stop);
      } catch (const demo::SweepInputError& e) {
        throw UsageError(e.what());
      }
    }
    const Profile profile = load_demo_profile(opt->config);
    make_out_dir(opt->out);
    std::atomic<bool> stop{false};
    StopSignals signals([&stop] { stop.store(true); }, 0.0);
    if (opt->worlds > 0) return run_many(profile, *opt, stop);
    const world::World w =
        opt->world_file.empty() ? world::generate_world(profile.world, opt->seed) : world::load_world(opt->world_file);
    return run_one(profile, *opt, w, stop);
  });
  add_demo_merge_command(app, registry);
}

}  // namespace tgboa::app
