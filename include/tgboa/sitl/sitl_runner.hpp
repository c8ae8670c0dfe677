#pragma once
// `tgboa sitl`: the simulated drone as its own process, as PX4 SITL is one.
// Three threads around one world:
//   - physics (1 kHz on core::Pacer): drains the received frames into the
//     Autopilot, steps it, sends what it emits over the MAVLink link and
//     publishes the pose on a pipeline::VehicleFeedback;
//   - MAVLink receive: link -> parser -> an SPSC ring of frames (full: the
//     newest frame is dropped and counted). With sitl.key_file the parser
//     has a SigningVerifier: a frame not signed with the key (unsigned,
//     another key) or not newer than its stream's last (a replay) never
//     reaches the autopilot and is counted (sitl.json mavlink.parser and
//     mavlink.signing); the physics thread signs what it sends with the
//     same Signer (link id sitl.link_id);
//   - camera (demo::WorldStreamer): renders the world from the newest pose
//     at demo.fps_hz, sends it as RTP (x264, RFC 6051 capture stamps), and
//     referees the flight with the world's FlightJudge.
// The flight ends when the judge says so (goal, collision, time limit), on
// the interrupt flag (SIGINT) or on the first error of any thread; every
// thread then returns within its next wait (physics 1 ms, receive 50 ms or
// at once through Link::interrupt, camera one frame).
//
// run_sitl() is called from the main thread and returns when every thread
// has ended; the result functions are plain, any thread.

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/demo/demo_params.hpp"
#include "tgboa/demo/flight_judge.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/ingest/rtp_sender_params.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/signing.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/sitl/autopilot.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world.hpp"

namespace tgboa::sitl {

struct SitlSettings {
  world::World world;
  dynamics::VehicleParams vehicle;
  dynamics::SimulationParams simulation;  // initial_position_m is replaced by the world's start
  control::ControllerParams control;
  AutopilotParams autopilot;
  plan::CameraParams camera;
  world::RenderParams render;
  demo::DemoParams demo;                  // drone and goal radius, camera fps, time limit
  ingest::RtpSenderParams sender;         // destination, codec; size and fps are set from the camera
  int width_px = 640;
  int height_px = 480;
  std::uint32_t render_seed = 1;
  std::string mavlink_url;                // link.hpp: udpin://, udpout://, serial://
  double time_limit_s = 0.0;              // > 0: overrides demo.time_limit_s
  double cruise_speed_m_s = 2.0;          // for the default time limit (demo::default_time_limit_s)
  const std::atomic<bool>* interrupt = nullptr;  // set from any thread (SIGINT) to end the flight early
  // Called from the main thread about once a second with a one-line status; may be empty.
  std::function<void(const std::string&)> progress;
};

struct SitlResult {
  std::string world;
  std::size_t obstacles = 0;
  double goal_distance_m = 0.0;
  double time_limit_s = 0.0;
  bool judged = false;       // the judge ended the flight (goal, collision, time limit, divergence)
  bool interrupted = false;  // SIGINT before that
  demo::FlightOutcome outcome;
  Mode final_mode = Mode::kPosctl;
  AutopilotCounters autopilot;
  mavlink::ParserStats parser;
  bool signing = false;              // sitl.key_file was set
  int signing_link_id = 0;
  mavlink::SigningStats signing_stats;
  std::uint64_t inbox_dropped = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t bytes_received = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t sends_without_peer = 0;
  std::string link;          // Link::describe() at the end
  std::string camera_destination;  // host:port
  double camera_fps = 0.0;
  std::uint64_t frames_streamed = 0;
  double physics_rate_hz = 0.0;
  std::uint64_t late_ticks = 0;    // physics wake-ups more than one period late
  std::int64_t max_lateness_ns = 0;
  std::string error;               // "" when fine: the first thread failure (link, streaming)
};

// Reads the signing key (core::ConfigError "sitl.key_file"), opens the link
// (throws core::ConfigError for a bad URL, std::runtime_error when it cannot
// be opened: nothing has started then), flies, returns.
[[nodiscard]] SitlResult run_sitl(const SitlSettings& settings);

// The time limit a flight through `world` gets with these settings.
[[nodiscard]] double sitl_time_limit_s(const SitlSettings& settings) noexcept;

// sitl.json (docs/sitl.md lists the keys).
[[nodiscard]] nlohmann::json sitl_result_json(const SitlResult& r);
// What `tgboa sitl` prints.
[[nodiscard]] std::string sitl_result_text(const SitlResult& r);

}  // namespace tgboa::sitl
