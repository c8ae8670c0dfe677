#pragma once
// One closed-loop flight through a world, end to end: the world camera
// renders what the vehicle sees, the real pipeline (binarize, label,
// correlate, plan, 1 kHz control and physics) decides and flies, and the
// flight is refereed. Also the no-avoidance baseline on the same world.
//
// Called from the main thread; fly_world starts the pipeline's threads (and,
// for RTP, a streaming thread) and returns when they have all ended.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "tgboa/demo/demo_params.hpp"
#include "tgboa/demo/flight_judge.hpp"
#include "tgboa/demo/region_truth.hpp"
#include "tgboa/ingest/rtp_sender_params.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world.hpp"

namespace tgboa::demo {

enum class Transport { kDirect, kRtp };

struct FlightSettings {
  pipeline::PipelineConfig pipeline;   // stages, controller, vehicle; telemetry outputs
  world::RenderParams render;
  DemoParams demo;
  Transport transport = Transport::kDirect;
  int width_px = 640;
  int height_px = 480;
  std::uint32_t render_seed = 1;       // background noise of the camera
  std::string video_path;              // annotated camera view; empty: none
  // RTP: the sender's settings (port, codec) and the live receiving source
  // on that port (the CLI's VideoSource adapter), made before streaming starts.
  ingest::RtpSenderParams sender;
  std::function<std::unique_ptr<pipeline::FrameSource>()> make_rtp_source;
  const std::atomic<bool>* interrupt = nullptr;  // set (any thread) to end the flight early
};

struct WorldFlight {
  FlightOutcome outcome;
  pipeline::RunResult run;
  // The decided blocked regions against the camera's truth; direct transport only.
  std::optional<RegionScore> regions;
  double time_limit_s = 0.0;
  std::string error;  // the source's or sender's failure, "" when fine
};

// Throws core::ConfigError / std::runtime_error for outputs that cannot be
// opened (nothing has started then).
[[nodiscard]] WorldFlight fly_world(const world::World& world, const FlightSettings& settings);

// Fly straight at the goal with the same vehicle, controller and cruise
// reference, eyes closed: what the world costs without avoidance.
[[nodiscard]] FlightOutcome fly_baseline(const world::World& world, const FlightSettings& settings);

}  // namespace tgboa::demo
