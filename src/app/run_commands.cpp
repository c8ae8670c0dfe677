// The real-time pipeline commands:
//   tgboa live --rtp PORT [--codec h264|jpeg] [--bind ADDR] [--duration S]
//              [--mavlink URL [--goal N,E,D] [--mavlink-engage]] ...
//   tgboa replay FILE [--realtime|--fast] [--loop N] ...
//   (live and replay: [--view udpout://HOST:PORT [--view-fps N] [--view-kbps N]])
//   tgboa send --port P [--host H] [--codec ...] [--fps N] [--frames N] [--scene layouts|moving]
// Wiring only: profile -> PipelineConfig, source, signals, summary.

#include <fmt/format.h>

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "stop_signals.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/autopilot/frames.hpp"
#include "tgboa/autopilot/mavlink_vehicle.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/pacer.hpp"
#include "tgboa/core/printable.hpp"
#include "tgboa/ingest/ntp_time.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/pipeline/run_summary.hpp"
#include "tgboa/pipeline/simulated_vehicle.hpp"
#include "tgboa/scene/obstacle_scene.hpp"
#include "tgboa/sources/video_frame_source.hpp"
#include "tgboa/view/ground_view.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::app {

namespace {

struct RunOutputs {
  std::string config;
  std::string jsonl;
  std::string summary;
  std::string csv;
  int select = 0;
  bool quiet = false;
  std::string view;  // udpout://HOST:PORT: the annotated camera to a ground station
  int view_fps = view::GroundViewParams{}.fps;
  int view_kbps = view::GroundViewParams{}.bitrate_kbps;
};

void add_output_options(CLI::App* sub, RunOutputs& o) {
  sub->add_option("--config", o.config, "YAML run profile (default: built-in, = pipelines/paper.yaml)");
  sub->add_option("--jsonl", o.jsonl, "Per-frame records, one JSON object per line");
  sub->add_option("--summary", o.summary, "Run summary as JSON (also printed as text at exit)");
  sub->add_option("--csv", o.csv, "Controller telemetry CSV (one row every pipeline.control_record_every steps)");
  sub->add_option("--select", o.select, "Always fly region K when it is free (reproduces the paper's runs)")
      ->check(CLI::Range(1, 256));
  sub->add_flag("--quiet", o.quiet, "No progress lines, only the summary");
  auto* view_opt = sub->add_option("--view", o.view,
                                   "Send the annotated camera to a ground station as RTP H.264: udpout://HOST:PORT "
                                   "(QGroundControl listens on UDP 5600)");
  sub->add_option("--view-fps", o.view_fps, "Most frames per second the view encodes (default 30)")
      ->check(CLI::Range(1, 240))
      ->needs(view_opt);
  sub->add_option("--view-kbps", o.view_kbps, "H.264 bitrate of the view (default 2000)")
      ->check(CLI::Range(100, 200000))
      ->needs(view_opt);
}

// The settings of --view; a bad URL is a usage error. Called before the
// source opens too, so a bad URL is the only line printed.
view::GroundViewParams view_params(const RunOutputs& o) {
  view::GroundViewParams params;
  params.fps = o.view_fps;
  params.bitrate_kbps = o.view_kbps;
  try {
    view::parse_view_url(o.view, params);
  } catch (const core::ConfigError& e) {
    throw UsageError(std::string("--view: ") + e.what());
  }
  return params;
}

// The --view observer, or null without --view.
std::unique_ptr<view::GroundView> make_view(const RunOutputs& o, const pipeline::PipelineConfig& config,
                                            const pipeline::Vehicle* vehicle) {
  if (o.view.empty()) return nullptr;
  return std::make_unique<view::GroundView>(view_params(o), config.vision, config.pipeline.max_width_px,
                                            config.pipeline.max_height_px, vehicle);
}

void check_writable(const std::string& path, const char* flag) {
  if (path.empty()) return;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
    throw UsageError(std::string(flag) + ": directory " + dir.string() + " does not exist");
  }
  // Caught here, before the source opens, so a bad path is the only line
  // printed; the pipeline still reports what only opening can find out.
  if (std::filesystem::is_directory(path, ec)) throw UsageError(std::string(flag) + ": " + path + " is a directory");
  const bool exists = std::filesystem::exists(path, ec);
  const std::string probe = exists ? path : (dir.empty() ? std::string(".") : dir.string());
  if (::access(probe.c_str(), W_OK) != 0) {
    throw UsageError(std::string(flag) + ": " + path + ": " + std::strerror(errno));
  }
}

pipeline::PipelineConfig make_config(const Profile& p, const RunOutputs& o, bool lock_step) {
  pipeline::PipelineConfig c = pipeline_config(p, lock_step);
  c.telemetry.jsonl_path = o.jsonl;
  c.telemetry.control_csv_path = o.csv;
  c.telemetry.progress = !o.quiet;
  c.forced_region = o.select;
  return c;
}

int run_and_report(const pipeline::PipelineConfig& config, pipeline::FrameSource& source, const RunOutputs& o,
                   double duration_s, pipeline::Vehicle* vehicle = nullptr) {
  // The view shows the vehicle's mode, so it needs the vehicle the pipeline
  // would otherwise build for itself (the same one: from the config).
  std::optional<pipeline::SimulatedVehicle> simulated;
  if (vehicle == nullptr && !o.view.empty()) vehicle = &simulated.emplace(config);
  const std::unique_ptr<view::GroundView> ground_view = make_view(o, config, vehicle);
  std::vector<pipeline::FrameObserver*> observers;
  if (ground_view) observers.push_back(ground_view.get());

  pipeline::RunResult result;
  {
    StopSignals signals([&source] { source.stop(); }, duration_s);
    if (ground_view) {
      if (!o.quiet) std::fprintf(stderr, "tgboa: view to %s\n", ground_view->describe().c_str());
      ground_view->start();
    }
    try {
      result = pipeline::run_pipeline(config, pipeline::PipelineParts{source, vehicle, observers});
    } catch (const std::runtime_error& e) {
      throw UsageError(e.what());  // an output that cannot be opened: nothing started
    }
    if (ground_view) ground_view->stop();
    if (signals.signal_received() != 0 && !o.quiet) {
      std::fprintf(stderr, "tgboa: signal %d: stopped cleanly\n", signals.signal_received());
    }
  }
  if (ground_view) {
    const view::GroundViewCounters v = ground_view->counters();
    fmt::print(stderr, "tgboa: view: {} frames sent to {}:{}, {} dropped (encoder busy), {} skipped (view rate){}{}\n",
               v.sent, ground_view->params().host, ground_view->params().port, v.dropped_busy, v.skipped_rate,
               ground_view->last_error().empty() ? "" : "; error: ", core::printable(ground_view->last_error()));
  }
  std::cout << pipeline::summary_text(result);
  if (!o.summary.empty()) {
    std::ofstream out(o.summary);
    out << pipeline::summary_json(result).dump(2) << "\n";
    out.close();  // a full disk shows up at the flush
    if (!out) {
      std::fprintf(stderr, "tgboa: %s: cannot write the summary\n", o.summary.c_str());
      return kExitFailure;
    }
  }
  std::cout.flush();
  if (result.error) {
    // The run failed in a stage: the summary above is complete and names it.
    std::fprintf(stderr, "tgboa: %s failed: %s\n", result.error->stage.c_str(),
                 core::printable(result.error->what).c_str());
    return kExitFailure;
  }
  if (!result.source_end.ok) {
    std::fprintf(stderr, "tgboa: stream error: %s\n", result.source_end.message.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_live_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    RunOutputs out;
    int port = 0;
    std::string codec;
    std::string bind;
    double duration_s = 0.0;
    std::string mavlink;
    std::vector<double> goal_ned_m;
    bool engage = false;
    std::string srtp_key;
    std::string mavlink_key;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("live", "Fly the pipeline on a live RTP stream (H.264 or JPEG over UDP)");
  sub->add_option("--rtp", opt->port, "UDP port to receive RTP on")->required()->check(CLI::Range(1, 65535));
  sub->add_option("--codec", opt->codec, "h264 (default) or jpeg; overrides ingest.codec")
      ->check(CLI::IsMember({"h264", "jpeg"}));
  sub->add_option("--bind", opt->bind, "Address to bind (overrides ingest.bind_address)");
  sub->add_option("--duration", opt->duration_s, "Stop after this many seconds (default: until SIGINT/SIGTERM)")
      ->check(CLI::PositiveNumber);
  auto* mavlink_opt = sub->add_option("--mavlink", opt->mavlink,
                                  "Drive a real autopilot: udpin://ADDR:PORT, udpout://HOST:PORT or "
                                  "serial:///dev/ttyX:BAUD (default: the simulated vehicle)");
  sub->add_option("--goal", opt->goal_ned_m, "Fly to this point of the autopilot's local frame, N,E,D in metres")
      ->delimiter(',')
      ->expected(3)
      ->needs(mavlink_opt);
  sub->add_flag("--mavlink-engage", opt->engage,
                "Arm and switch to OFFBOARD/GUIDED by itself (default: the pilot does; sets mavlink.engage)")
      ->needs(mavlink_opt);
  sub->add_option("--srtp-key", opt->srtp_key,
                  "Accept only SRTP authenticated with this key file (sets ingest.srtp_key_file; docs/security.md)");
  sub->add_option("--mavlink-key", opt->mavlink_key,
                  "Sign MAVLink and accept only frames signed with this 32-byte key file (sets mavlink.key_file)")
      ->needs(mavlink_opt);
  add_output_options(sub, opt->out);
  registry.add(sub, [opt] {
    StopSignals::block();
    Profile profile = load_profile(opt->out.config);
    if (opt->engage) profile.mavlink.engage = true;
    if (!opt->srtp_key.empty()) profile.ingest.srtp_key_file = opt->srtp_key;
    if (!opt->mavlink_key.empty()) profile.mavlink.key_file = opt->mavlink_key;
    if (opt->codec == "jpeg") profile.ingest.codec = ingest::Codec::kJpeg;
    if (opt->codec == "h264") profile.ingest.codec = ingest::Codec::kH264;
    if (!opt->bind.empty()) profile.ingest.bind_address = opt->bind;
    profile.validate();
    for (const auto* p : {&opt->out.jsonl, &opt->out.summary, &opt->out.csv}) check_writable(*p, "output");
    if (!opt->out.view.empty()) (void)view_params(opt->out);
    pipeline::PipelineConfig config = make_config(profile, opt->out, false);
    std::unique_ptr<autopilot::MavlinkVehicle> vehicle;
    if (!opt->mavlink.empty()) {
      for (const double g : opt->goal_ned_m) {
        if (!std::isfinite(g)) throw UsageError("--goal: N,E,D must be finite numbers");
      }
      if (opt->goal_ned_m.size() == 3) {
        config.has_goal = true;
        config.goal_world_m =
            autopilot::ned_to_flu({opt->goal_ned_m[0], opt->goal_ned_m[1], opt->goal_ned_m[2]});
      }
      // Opened before the video, so a bad URL or a busy port is the only line printed.
      std::unique_ptr<mavlink::Link> link;
      try {
        link = mavlink::open_link(opt->mavlink);
      } catch (const std::exception& e) {
        throw UsageError(std::string("--mavlink: ") + e.what());
      }
      vehicle = std::make_unique<autopilot::MavlinkVehicle>(std::move(link), opt->mavlink, profile.mavlink, config);
    }
    sources::VideoFrameSource source(ingest::VideoSource::open_rtp(opt->port, profile.ingest), true, 1);
    if (!opt->out.quiet) {
      std::fprintf(stderr, "tgboa: receiving %s\n", source.describe().c_str());
      if (vehicle) std::fprintf(stderr, "tgboa: vehicle %s\n", vehicle->describe().c_str());
    }
    return run_and_report(config, source, opt->out, opt->duration_s, vehicle.get());
  });
}

void add_replay_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    RunOutputs out;
    std::string file;
    bool realtime = false;
    bool fast = false;
    int loops = 1;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("replay", "Replay a recorded video through the pipeline, every frame, lock-step");
  sub->add_option("file", opt->file, "Any video file GStreamer can demux and decode")->required();
  auto* rt = sub->add_flag("--realtime", opt->realtime, "Pace at the file's frame rate");
  auto* fast = sub->add_flag("--fast", opt->fast, "As fast as possible (default)");
  rt->excludes(fast);
  sub->add_option("--loop", opt->loops, "Play the file N times (soak runs); PTS keeps increasing")
      ->check(CLI::Range(1, 1000000));
  add_output_options(sub, opt->out);
  registry.add(sub, [opt] {
    StopSignals::block();
    const Profile profile = load_profile(opt->out.config);
    for (const auto* p : {&opt->out.jsonl, &opt->out.summary, &opt->out.csv}) check_writable(*p, "output");
    if (!opt->out.view.empty()) (void)view_params(opt->out);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(opt->file, ec)) throw UsageError(opt->file + ": no such file");
    sources::VideoFrameSource source(ingest::VideoSource::open_file(opt->file, opt->realtime, profile.ingest), false,
                            opt->loops);
    return run_and_report(make_config(profile, opt->out, true), source, opt->out, 0.0);
  });
}

void add_send_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    ingest::RtpSenderParams sender;
    std::string codec = "h264";
    std::string scene = "layouts";
    std::uint64_t frames = 0;
    double duration_s = 10.0;
    std::uint32_t seed = 1;
    int frames_per_layout = 90;
    std::string srtp_cipher = "aes-128-icm";
    std::string srtp_auth;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("send", "Stream a synthetic obstacle scene over RTP (the loopback test sender)");
  sub->add_option("--host", opt->sender.host, "Destination address (default 127.0.0.1)");
  sub->add_option("--port", opt->sender.port, "Destination UDP port")->required()->check(CLI::Range(1, 65535));
  sub->add_option("--codec", opt->codec, "h264 (default) or jpeg")->check(CLI::IsMember({"h264", "jpeg"}));
  sub->add_option("--fps", opt->sender.fps, "Frame rate (default 90)")->check(CLI::Range(1, 1000));
  sub->add_option("--width", opt->sender.width_px, "Frame width (default 640)")->check(CLI::Range(16, 4096));
  sub->add_option("--height", opt->sender.height_px, "Frame height (default 480)")->check(CLI::Range(16, 4096));
  sub->add_option("--duration", opt->duration_s, "Seconds to stream (default 10)")->check(CLI::PositiveNumber);
  sub->add_option("--frames", opt->frames, "Frames to stream (overrides --duration)");
  sub->add_option("--scene", opt->scene, "layouts: the paper's three obstacle layouts in turn; moving: drifting obstacles")
      ->check(CLI::IsMember({"layouts", "moving"}));
  sub->add_option("--seed", opt->seed, "Scene seed");
  sub->add_option("--frames-per-layout", opt->frames_per_layout, "Layout scene: frames before the next layout")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--srtp-key", opt->sender.srtp_key_file, "Send SRTP with this key file (srtpenc; docs/security.md)");
  sub->add_option("--srtp-cipher", opt->srtp_cipher, "SRTP cipher: aes-128-icm (default), aes-256-icm, aes-128-gcm, aes-256-gcm")
      ->check(CLI::IsMember({"aes-128-icm", "aes-256-icm", "aes-128-gcm", "aes-256-gcm"}));
  sub->add_option("--srtp-auth", opt->srtp_auth, "SRTP authentication: hmac-sha1-80 (default for ICM), hmac-sha1-32, null (GCM, its default)")
      ->check(CLI::IsMember({"hmac-sha1-80", "hmac-sha1-32", "null"}));
  registry.add(sub, [opt] {
    StopSignals::block();
    ingest::RtpSenderParams params = opt->sender;
    for (const auto& c : ingest::kSrtpCipherChoices) {
      if (c.name == opt->srtp_cipher) params.srtp_cipher = c.value;
    }
    params.srtp_auth = ingest::srtp_is_gcm(params.srtp_cipher) ? ingest::SrtpAuth::kNull : ingest::SrtpAuth::kHmacSha1_80;
    for (const auto& a : ingest::kSrtpAuthChoices) {
      if (a.name == opt->srtp_auth) params.srtp_auth = a.value;
    }
    try {
      params.validate();
    } catch (const core::ConfigError& e) {
      throw UsageError(std::string("--srtp-auth: ") + e.what());
    }
    params.codec = opt->codec == "jpeg" ? ingest::Codec::kJpeg : ingest::Codec::kH264;
    const std::uint64_t frames =
        opt->frames > 0 ? opt->frames : static_cast<std::uint64_t>(std::llround(opt->duration_s * params.fps));
    scene::ObstacleScene scene =
        opt->scene == "moving"
            ? scene::ObstacleScene::moving(params.width_px, params.height_px, 6, 3.0, opt->seed)
            : scene::ObstacleScene::layouts(params.width_px, params.height_px,
                                            {{1, 9, 10, 11, 12, 13}, {2, 9, 10, 11, 12, 13}, {1, 8}},
                                            opt->frames_per_layout, opt->seed);
    ingest::RtpSender sender = ingest::RtpSender::open(params);
    std::atomic<bool> stop{false};
    StopSignals signals([&stop] { stop.store(true); }, 0.0);
    // Frame i is sent at start + i periods (absolute deadlines: no drift).
    core::Pacer pacer(params.fps);
    cv::Mat frame;
    std::uint64_t sent = 0;
    for (std::uint64_t i = 0; i < frames && !stop.load(); ++i) {
      scene.render(i, frame);
      if (!sender.push(vision::gray_view_of(frame), static_cast<std::int64_t>(i) * pacer.period_ns())) break;
      ++sent;
      (void)pacer.wait_next();
    }
    const ingest::Status st = sender.finish();
    std::fprintf(stderr, "tgboa send: %llu frames to %s:%d (%s; %llu sent more than a frame late)\n",
                 static_cast<unsigned long long>(sent), params.host.c_str(), params.port,
                 st.ok ? "ok" : st.message.c_str(), static_cast<unsigned long long>(pacer.late_ticks()));
    return st.ok ? kExitOk : kExitFailure;
  });
}

}  // namespace tgboa::app
