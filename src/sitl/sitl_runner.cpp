#include "tgboa/sitl/sitl_runner.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/core/pacer.hpp"
#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/demo/world_frame_source.hpp"
#include "tgboa/demo/world_stats.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"

namespace tgboa::sitl {

namespace {

using namespace std::chrono_literals;

// Enough for a burst of a ground station's setpoints, commands and
// heartbeats between two 1 ms physics steps, many times over.
constexpr std::size_t kInboxFrames = 256;
constexpr auto kReceiveTimeout = 50ms;

class LinkSink final : public MessageSink {
 public:
  explicit LinkSink(mavlink::Link& link) : link_(link) {}
  // Physics thread. A datagram the OS refuses is counted by the link.
  void send(const std::uint8_t* frame, std::size_t length) noexcept override { (void)link_.send(frame, length); }

 private:
  mavlink::Link& link_;
};

pipeline::VehicleSnapshot snapshot_of(const Autopilot& ap) noexcept {
  pipeline::VehicleSnapshot v;
  v.t_s = ap.time_s();
  v.p_world_m = ap.state().position_m();
  v.v_world_m_s = ap.state().velocity_m_s();
  v.euler_rad = ap.state().euler_rad();
  v.mode = ap.mode() == Mode::kOffboard ? pipeline::FlightMode::kFlying : pipeline::FlightMode::kHolding;
  return v;
}

// The first failure of any thread, and the stop every thread watches.
class RunControl {
 public:
  explicit RunControl(mavlink::Link& link) : link_(link) {}
  void fail(const std::string& what) {
    {
      std::lock_guard lock(mutex_);
      if (error_.empty()) error_ = what;
    }
    stop();
  }
  // Any thread; the streamer is attached once it exists.
  void stop() noexcept {
    stop_.store(true, std::memory_order_relaxed);
    link_.interrupt();
    if (demo::WorldStreamer* s = streamer_.load(std::memory_order_acquire)) s->stop();
  }
  void attach(demo::WorldStreamer* streamer) noexcept {
    streamer_.store(streamer, std::memory_order_release);
    if (stopping()) streamer->stop();
  }
  [[nodiscard]] bool stopping() const noexcept { return stop_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::string error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  mavlink::Link& link_;
  std::atomic<bool> stop_{false};
  std::atomic<demo::WorldStreamer*> streamer_{nullptr};
  mutable std::mutex mutex_;
  std::string error_;
};

// What the main thread's progress line shows; written by the physics thread.
struct LiveStatus {
  std::atomic<bool> offboard{false};
  std::atomic<std::uint64_t> setpoints{0};
  std::atomic<bool> diverged{false};
};

}  // namespace

double sitl_time_limit_s(const SitlSettings& s) noexcept {
  if (s.time_limit_s > 0.0) return s.time_limit_s;
  if (s.demo.time_limit_s > 0.0) return s.demo.time_limit_s;
  return demo::default_time_limit_s(s.world, s.cruise_speed_m_s);
}

SitlResult run_sitl(const SitlSettings& settings) {
  SitlResult out;
  out.world = settings.world.name;
  out.obstacles = settings.world.obstacles.size();
  out.goal_distance_m = (settings.world.goal_m - settings.world.start_m).norm();
  out.time_limit_s = sitl_time_limit_s(settings);
  out.camera_destination = fmt::format("{}:{}", settings.sender.host, settings.sender.port);
  out.camera_fps = settings.demo.fps_hz;

  // The key first: a key file that cannot be used is the one line printed,
  // before a socket is bound or a frame sent.
  std::unique_ptr<mavlink::Signer> signer;
  if (!settings.autopilot.key_file.empty()) {
    std::vector<std::uint8_t> bytes =
        core::read_key_file(settings.autopilot.key_file, mavlink::kSecretKeyLength, "sitl.key_file");
    mavlink::SecretKey key{};
    if (!mavlink::take_secret_key(bytes, key)) {
      throw core::ConfigError("sitl.key_file", "not a 32-byte MAVLink signing key");
    }
    signer = std::make_unique<mavlink::Signer>(key, static_cast<std::uint8_t>(settings.autopilot.link_id));
    mavlink::wipe_secret_key(key);
  }
  const std::unique_ptr<mavlink::Link> link = mavlink::open_link(settings.mavlink_url);
  LinkSink sink(*link);
  Autopilot::Config config;
  config.signer = signer.get();
  config.vehicle = settings.vehicle;
  config.simulation = settings.simulation;
  config.control = settings.control;
  config.autopilot = settings.autopilot;
  config.start_world_m = settings.world.start_m;
  Autopilot autopilot(config, sink);
  out.physics_rate_hz = 1.0 / autopilot.step_s();

  pipeline::VehicleFeedback feedback(snapshot_of(autopilot));
  demo::WorldView view(settings.world, settings.camera, settings.width_px, settings.height_px, settings.render,
                       settings.demo, out.time_limit_s, settings.render_seed, nullptr, settings.interrupt);
  ingest::RtpSenderParams sender = settings.sender;
  sender.width_px = settings.width_px;
  sender.height_px = settings.height_px;
  sender.fps = static_cast<int>(std::lround(settings.demo.fps_hz));
  demo::WorldStreamer streamer(view, feedback, sender);

  core::SpscRing<mavlink::Frame> inbox(kInboxFrames, core::FullPolicy::kDropNewest);
  RunControl run(*link);
  run.attach(&streamer);
  LiveStatus status;
  mavlink::Parser parser;
  // The receive thread's; with it only frames signed with the key reach the inbox.
  std::unique_ptr<mavlink::SigningVerifier> verifier;
  if (signer) {
    verifier = std::make_unique<mavlink::SigningVerifier>(*signer, settings.autopilot.accept_unsigned_heartbeat);
    parser.set_verifier(verifier.get());
  }
  std::uint64_t late_ticks = 0;
  std::int64_t max_lateness_ns = 0;

  std::thread physics([&] {
    try {
      core::Pacer pacer(1.0 / autopilot.step_s());
      mavlink::Frame frame;
      while (!run.stopping()) {
        while (inbox.try_pop(frame)) autopilot.handle(frame);
        autopilot.step();
        feedback.publish(snapshot_of(autopilot));
        status.offboard.store(autopilot.mode() == Mode::kOffboard, std::memory_order_relaxed);
        status.setpoints.store(autopilot.counters().velocity_setpoints + autopilot.counters().position_setpoints,
                               std::memory_order_relaxed);
        if (autopilot.diverged()) {
          // The model keeps its last finite state, so the judge would never see it.
          status.diverged.store(true);
          run.stop();
          break;
        }
        (void)pacer.wait_next();
      }
      late_ticks = pacer.late_ticks();
      max_lateness_ns = pacer.max_lateness_ns();
    } catch (const std::exception& e) {
      run.fail(std::string("physics: ") + e.what());
    }
  });
  std::thread receiver([&] {
    try {
      std::array<std::uint8_t, 4096> buf{};
      while (!run.stopping()) {
        const std::size_t n = link->receive(buf.data(), buf.size(), kReceiveTimeout);
        parser.feed(buf.data(), n, [&](const mavlink::Frame& f) { (void)inbox.push(f, [] { return false; }); });
      }
    } catch (const std::exception& e) {
      run.fail(std::string("mavlink: ") + e.what());
    }
  });
  std::thread camera([&] {
    try {
      const std::string error = streamer.run([&] { run.stop(); });
      if (!error.empty()) run.fail("camera: " + error);
    } catch (const std::exception& e) {
      run.fail(std::string("camera: ") + e.what());
    }
    run.stop();
  });

  // The main thread: progress, and the interrupt for the case the camera
  // thread is not rendering (still opening its encoder).
  auto next_progress = std::chrono::steady_clock::now() + 1s;
  while (!run.stopping()) {
    std::this_thread::sleep_for(50ms);
    if (settings.interrupt != nullptr && settings.interrupt->load()) run.stop();
    if (settings.progress && std::chrono::steady_clock::now() >= next_progress) {
      next_progress += 1s;
      const pipeline::VehicleSnapshot v = feedback.latest();
      settings.progress(fmt::format("t {:.1f} s  {}  {} setpoints  goal {:.1f} m", v.t_s,
                                    status.offboard.load() ? "OFFBOARD" : "POSCTL", status.setpoints.load(),
                                    (settings.world.goal_m - v.p_world_m).norm()));
    }
  }
  camera.join();
  receiver.join();
  physics.join();

  out.error = run.error();
  out.outcome = view.judge().outcome();
  out.judged = view.judge().over();
  if (status.diverged.load()) {
    out.outcome.diverged = true;
    out.judged = true;
  }
  out.interrupted = !out.judged && settings.interrupt != nullptr && settings.interrupt->load();
  if (!out.judged) out.outcome.final_position_m = autopilot.state().position_m();
  out.final_mode = autopilot.mode();
  out.autopilot = autopilot.counters();
  out.parser = parser.stats();
  out.signing = signer != nullptr;
  out.signing_link_id = settings.autopilot.link_id;
  if (verifier) out.signing_stats = verifier->stats();
  out.inbox_dropped = inbox.dropped();
  const mavlink::LinkStats& ls = link->stats();
  out.bytes_sent = ls.bytes_sent.load();
  out.bytes_received = ls.bytes_received.load();
  out.send_errors = ls.send_errors.load();
  out.sends_without_peer = ls.sends_without_peer.load();
  out.link = link->describe();
  out.frames_streamed = streamer.frames_sent();
  out.late_ticks = late_ticks;
  out.max_lateness_ns = max_lateness_ns;
  return out;
}

nlohmann::json sitl_result_json(const SitlResult& r) {
  using nlohmann::json;
  const AutopilotCounters& c = r.autopilot;
  const mavlink::ParserStats& p = r.parser;
  json j = {
      {"world", r.world},
      {"obstacles", r.obstacles},
      {"goal_distance_m", r.goal_distance_m},
      {"time_limit_s", r.time_limit_s},
      {"judged", r.judged},
      {"interrupted", r.interrupted},
      {"outcome", r.judged ? r.outcome.end_reason() : (r.interrupted ? "interrupted" : "stopped")},
      {"flight", demo::outcome_json(r.outcome)},
      {"final_mode", to_string(r.final_mode)},
      {"setpoints", {{"velocity", c.velocity_setpoints}, {"position", c.position_setpoints},
                     {"rejected", c.rejected_setpoints}}},
      {"commands", {{"received", c.commands},
                    {"accepted", c.command_results[0]},
                    {"temporarily_rejected", c.command_results[1]},
                    {"denied", c.command_results[2]},
                    {"unsupported", c.command_results[3]},
                    {"failed", c.command_results[4]}}},
      {"offboard", {{"entries", c.offboard_entries}, {"auto_entries", c.auto_offboard_entries},
                    {"losses", c.offboard_losses}}},
      {"frames_for_other_systems", c.frames_for_other_systems},
      {"frames_ignored", c.frames_ignored},
      {"sent", {{"heartbeat", c.heartbeats_sent}, {"local_position_ned", c.positions_sent},
                {"attitude", c.attitudes_sent}, {"odometry", c.odometry_sent}, {"command_ack", c.acks_sent}}},
      {"mavlink", {{"link", r.link},
                   {"bytes_sent", r.bytes_sent},
                   {"bytes_received", r.bytes_received},
                   {"send_errors", r.send_errors},
                   {"sends_without_peer", r.sends_without_peer},
                   {"inbox_dropped", r.inbox_dropped},
                   {"parser", {{"bytes", p.bytes},
                               {"frames", p.frames},
                               {"garbage_bytes", p.garbage_bytes},
                               {"bad_crc", p.bad_crc},
                               {"unknown_id", p.unknown_id},
                               {"truncated", p.truncated},
                               {"v1_frames", p.v1_frames},
                               {"signed_dropped", p.signed_dropped},
                               {"bad_signature", p.bad_signature},
                               {"replayed", p.replayed},
                               {"unsigned_dropped", p.unsigned_dropped},
                               {"unknown_incompat", p.unknown_incompat},
                               {"sequence_gaps", p.sequence_gaps},
                               {"peers_overflow", p.peers_overflow}}},
                   {"signing", {{"enabled", r.signing},
                                {"link_id", r.signing_link_id},
                                {"accepted", r.signing_stats.accepted},
                                {"bad_signature", r.signing_stats.bad_signature},
                                {"replayed", r.signing_stats.replayed},
                                {"stale_new_stream", r.signing_stats.stale_new_stream},
                                {"streams_full", r.signing_stats.streams_full},
                                {"unsigned_accepted", r.signing_stats.unsigned_accepted},
                                {"unsigned_rejected", r.signing_stats.unsigned_rejected}}}}},
      {"camera", {{"destination", r.camera_destination}, {"fps", r.camera_fps}, {"frames_streamed", r.frames_streamed}}},
      {"physics", {{"rate_hz", r.physics_rate_hz},
                   {"steps", c.steps},
                   {"late_ticks", r.late_ticks},
                   {"max_lateness_us", static_cast<double>(r.max_lateness_ns) / 1e3}}},
  };
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

std::string sitl_result_text(const SitlResult& r) {
  const demo::FlightOutcome& o = r.outcome;
  const AutopilotCounters& c = r.autopilot;
  std::string s = fmt::format("world {}: {} obstacles, goal {:.1f} m ahead, time limit {:.1f} s\n", r.world,
                              r.obstacles, r.goal_distance_m, r.time_limit_s);
  const std::string verdict = r.judged ? (o.success() ? "SUCCESS" : "FAILED") : "NOT JUDGED";
  const std::string reason = r.judged ? o.end_reason() : (r.interrupted ? "interrupted" : "stopped");
  s += fmt::format("flight: {} ({}), {} collision{}, min clearance {:.2f} m, ", verdict, reason, o.collided ? 1 : 0,
                   o.collided ? "" : "s", o.min_clearance_m);
  s += std::isfinite(o.time_to_goal_s) ? fmt::format("time to goal {:.1f} s", o.time_to_goal_s)
                                       : fmt::format("flew {:.1f} s, {:.1f} m short", o.flight_time_s,
                                                     o.final_distance_m);
  s += fmt::format(", path {:.1f} m, ended in {}\n", o.path_length_m, to_string(r.final_mode));
  s += fmt::format(
      "mavlink in: {} velocity + {} position setpoints ({} rejected), {} commands ({} accepted), offboard entered {}x, "
      "lost {}x, {} frames for other systems\n",
      c.velocity_setpoints, c.position_setpoints, c.rejected_setpoints, c.commands, c.command_results[0],
      c.offboard_entries, c.offboard_losses, c.frames_for_other_systems);
  s += fmt::format(
      "mavlink out: {} heartbeats, {} positions, {} attitudes, {} odometry, {} acks over {} ({} sends before a peer)\n",
      c.heartbeats_sent, c.positions_sent, c.attitudes_sent, c.odometry_sent, c.acks_sent, r.link,
      r.sends_without_peer);
  s += fmt::format("parser: {} frames, {} bad CRC, {} unknown ids, {} sequence gaps; {} dropped at the inbox\n",
                   r.parser.frames, r.parser.bad_crc, r.parser.unknown_id, r.parser.sequence_gaps, r.inbox_dropped);
  if (r.signing) {
    s += fmt::format("signing: on (link id {}): {} signed frames accepted; ignored: {} bad signature, {} replayed "
                     "({} stale new streams, {} over the stream table), {} unsigned\n",
                     r.signing_link_id, r.signing_stats.accepted, r.parser.bad_signature, r.parser.replayed,
                     r.signing_stats.stale_new_stream, r.signing_stats.streams_full, r.parser.unsigned_dropped);
  } else {
    s += "signing: off (sitl.key_file unset: any sender on the link is obeyed)\n";
  }
  s += fmt::format("camera: {} frames streamed to {} at {:.0f} fps; physics: {} steps at {:.0f} Hz, {} late ticks "
                   "(max lateness {:.0f} us)\n",
                   r.frames_streamed, r.camera_destination, r.camera_fps, c.steps, r.physics_rate_hz, r.late_ticks,
                   static_cast<double>(r.max_lateness_ns) / 1e3);
  return s;
}

}  // namespace tgboa::sitl
