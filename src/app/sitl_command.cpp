// tgboa sitl [--world FILE | --seed N] [--profile FILE] --rtp HOST:PORT --mavlink URL [--auto-offboard]
//            [--time-limit S] [--out DIR] [--json] [--quiet] [--srtp-key FILE] [--mavlink-key FILE]
// The simulated drone as its own process, like PX4 SITL: camera frames out
// over RTP, MAVLink in and out. Wiring only: profile, world, flags ->
// sitl::SitlSettings -> sitl::run_sitl(); the summary is sitl's.

#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "json_file.hpp"
#include "stop_signals.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/autopilot/frames.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/demo/world_json.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/mavlink/signing.hpp"
#include "tgboa/sitl/sitl_runner.hpp"
#include "tgboa/world/world_file.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::app {

namespace {

struct SitlOptions {
  std::string world_file;
  std::uint32_t seed = 1;
  std::string profile;
  std::string rtp;
  std::string mavlink;
  bool auto_offboard = false;
  double time_limit_s = 0.0;
  std::string out;
  bool json_summary = false;
  bool quiet = false;
  std::string srtp_key;
  std::string mavlink_key;
};

// HOST:PORT, the port 1..65535; UsageError otherwise.
void parse_host_port(const std::string& text, std::string& host, int& port) {
  const std::size_t colon = text.rfind(':');
  const auto bad = [&] { return UsageError("--rtp: expected HOST:PORT, got '" + text + "'"); };
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) throw bad();
  const char* first = text.data() + colon + 1;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, port);
  if (ec != std::errc() || end != last || port < 1 || port > 65535) throw bad();
  host = text.substr(0, colon);
}

int run_sitl_command(const SitlOptions& opt) {
  StopSignals::block();
  const Profile profile = load_demo_profile(opt.profile);
  sitl::SitlSettings s;
  parse_host_port(opt.rtp, s.sender.host, s.sender.port);
  if (!std::isfinite(opt.time_limit_s) || opt.time_limit_s < 0.0) throw UsageError("--time-limit: must be a finite number of seconds");
  (void)mavlink::parse_link_url(opt.mavlink);  // a bad URL is a usage error, before anything starts
  s.mavlink_url = opt.mavlink;
  if (!opt.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.out, ec);
    if (ec || !std::filesystem::is_directory(opt.out)) throw UsageError("--out: cannot create directory " + opt.out);
  }
  s.world = opt.world_file.empty() ? world::generate_world(profile.world, opt.seed) : world::load_world(opt.world_file);
  s.vehicle = profile.vehicle;
  s.simulation = profile.simulation;
  s.control = profile.control;
  s.autopilot = profile.sitl;
  if (opt.auto_offboard) s.autopilot.auto_offboard = true;
  s.camera = profile.camera;
  s.render = profile.render;
  s.demo = profile.demo;
  s.sender.codec = ingest::Codec::kH264;
  // The link's SRTP suite is the profile's (the receiver reads the same one).
  s.sender.srtp_key_file = opt.srtp_key;
  s.sender.srtp_cipher = profile.ingest.srtp_cipher;
  s.sender.srtp_auth = profile.ingest.srtp_auth;
  // The camera thread opens the sender (and reads the key) only once the
  // flight runs; read it here too, so a bad key file is the one line printed (exit 2).
  if (!s.sender.srtp_key_file.empty()) {
    (void)core::read_key_file(s.sender.srtp_key_file, ingest::srtp_master_length_bytes(s.sender.srtp_cipher),
                              "--srtp-key");
  }
  if (!opt.mavlink_key.empty()) s.autopilot.key_file = opt.mavlink_key;
  // run_sitl() reads it again before it binds the link; here it is read
  // before the start-up line, so a bad key file is the one line printed.
  if (!s.autopilot.key_file.empty()) {
    (void)core::read_key_file(s.autopilot.key_file, mavlink::kSecretKeyLength, "sitl.key_file");
  }
  s.time_limit_s = opt.time_limit_s;
  s.cruise_speed_m_s = profile.reference.cruise_speed_m_s;
  // Before the flight, so the companion side can read the goal it flies to
  // (tools/demo --mavlink starts `tgboa live --goal` from it).
  if (!opt.out.empty()) write_json_file(opt.out + "/world.json", demo::world_json(s.world));
  std::atomic<bool> stop{false};
  s.interrupt = &stop;
  const bool chatty = !opt.quiet && !opt.json_summary;
  if (chatty) {
    s.progress = [](const std::string& line) { std::fprintf(stderr, "tgboa sitl: %s\n", line.c_str()); };
    const Eigen::Vector3d goal_ned = autopilot::flu_to_ned(s.world.goal_m);
    std::fprintf(stderr,
                 "tgboa sitl: world %s, %zu obstacles, goal N,E,D = %.2f,%.2f,%.2f; camera RTP to %s:%d; MAVLink %s%s\n",
                 s.world.name.c_str(), s.world.obstacles.size(), goal_ned.x(), goal_ned.y(), goal_ned.z(),
                 s.sender.host.c_str(), s.sender.port, opt.mavlink.c_str(), opt.auto_offboard ? " (auto offboard)" : "");
  }
  StopSignals signals([&stop] { stop.store(true); }, 0.0);
  sitl::SitlResult r;
  try {
    r = sitl::run_sitl(s);
  } catch (const core::ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tgboa sitl: %s\n", e.what());
    return kExitFailure;
  }
  const nlohmann::json j = sitl::sitl_result_json(r);
  if (!opt.out.empty()) {
    write_json_file(opt.out + "/sitl.json", j);
  }
  if (opt.json_summary) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << sitl::sitl_result_text(r);
    if (!opt.out.empty()) std::cout << "outputs in " << opt.out << ": sitl.json, world.json\n";
  }
  std::cout.flush();
  if (!r.error.empty()) {
    std::fprintf(stderr, "tgboa sitl: %s\n", r.error.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_sitl_command(CLI::App& app, CommandRegistry& registry) {
  auto opt = std::make_shared<SitlOptions>();
  CLI::App* sub = app.add_subcommand(
      "sitl", "The simulated drone as its own process, like PX4 SITL: camera over RTP, MAVLink (docs/sitl.md)");
  auto* world_opt = sub->add_option("--world", opt->world_file, "World file (YAML, docs/world.md)");
  auto* seed_opt = sub->add_option("--seed", opt->seed, "Seed of the generated world (default 1)");
  world_opt->excludes(seed_opt);
  sub->add_option("--profile", opt->profile, "YAML profile read on top of the demo's (pipelines/demo.yaml)");
  sub->add_option("--rtp", opt->rtp, "Where the camera stream goes: HOST:PORT (x264 over RTP)")->required();
  sub->add_option("--mavlink", opt->mavlink,
                  "MAVLink link: udpin://ADDR:PORT, udpout://HOST:PORT or serial:///dev/ttyX:BAUD")
      ->required();
  sub->add_flag("--auto-offboard", opt->auto_offboard,
                "Enter OFFBOARD by itself once setpoints have streamed for 0.5 s (tests)");
  sub->add_option("--time-limit", opt->time_limit_s,
                  "Simulated seconds before the flight is judged timed out (default: the demo's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "Write sitl.json and world.json into this directory");
  sub->add_flag("--json", opt->json_summary, "Print the summary as one JSON object on stdout");
  sub->add_flag("--quiet", opt->quiet, "No progress output");
  sub->add_option("--srtp-key", opt->srtp_key, "Send the camera as SRTP with this key file (docs/security.md)");
  sub->add_option("--mavlink-key", opt->mavlink_key,
                  "Sign MAVLink and believe only frames signed with this key file (sets sitl.key_file)");
  registry.add(sub, [opt] { return run_sitl_command(*opt); });
}

}  // namespace tgboa::app
