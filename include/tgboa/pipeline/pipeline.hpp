#pragma once
// The real-time pipeline of DESIGN.md's data flow, composed in one place:
//
//   source ─► ingest ─ring─► binarize ─ring─► label ─ring─► correlate ─ring─► plan ══mailbox══► control (1 kHz)
//                                   every stage ─► telemetry queue ─► writer
//
// One thread per stage; links are SPSC rings of frame-slot indices from a
// preallocated pool, so frames are never copied between stages and the
// steady state allocates nothing. Live (a live source): a frame that finds
// no free slot is dropped and counted; inter-stage rings hold the whole pool
// and cannot overflow; the mailbox is drained by the controller every step,
// which flies the newest plan; the control thread wakes on absolute 1 kHz
// deadlines. Lock-step (replay): every frame is processed (backpressure,
// nothing dropped) and simulated time follows frame PTS, so two runs of the
// same file give identical plans and flights.
//
// run_pipeline() is called from the main thread and returns once the source
// ended (end of stream, error, or FrameSource::stop() from any thread) and
// every stage has drained.

#include <cstdint>
#include <string>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/state.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/pipeline/frame_source.hpp"
#include "tgboa/pipeline/pipeline_params.hpp"
#include "tgboa/pipeline/telemetry_writer.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_params.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::pipeline {

struct PipelineConfig {
  vision::VisionParams vision;
  plan::CameraParams camera;
  plan::PlanParams plan;
  PipelineParams pipeline;
  dynamics::VehicleParams vehicle;
  dynamics::SimulationParams simulation;
  control::ControllerParams control;
  plan::ReferenceParams reference;
  TelemetryOutputs telemetry;
  bool lock_step = false;   // replay: deterministic, simulated time follows PTS
  int forced_region = 0;    // > 0: always fly this region when free (paper runs)
  // Closed-loop flight (tgboa demo): the control thread publishes the state
  // here (see vehicle_feedback.hpp); with has_goal the plan thread aims at
  // goal_world_m from the published position instead of plan.goal_direction,
  // and shortens the vector when the goal is nearer than plan.distance_m.
  VehicleFeedback* feedback = nullptr;
  bool has_goal = false;
  Eigen::Vector3d goal_world_m = Eigen::Vector3d::Zero();
};

struct LinkCounters {
  std::uint64_t pushed = 0;
  std::uint64_t dropped = 0;
};

struct ControlStats {
  core::LatencyHistogram wake_lateness;  // live only
  std::uint64_t overruns = 0;            // wake-ups later than one period
  std::uint64_t steps = 0;
  std::uint64_t plans_received = 0;
  std::uint64_t plans_superseded = 0;    // drained but replaced by a newer one in the same step
  std::uint64_t stale_periods = 0;
  std::uint64_t failsafe_activations = 0;
  std::uint64_t escapes = 0;
  bool landed_by_failsafe = false;
  std::uint64_t replans = 0;
  std::uint64_t saturated_steps = 0;
  double peak_tilt_rad = 0.0;
  double simulated_s = 0.0;
  bool realtime_scheduling = false;
  bool memory_locked = false;
  std::string scheduling_note;
  dynamics::State final_state;
  std::string final_mode;
  int final_region = 0;
  bool diverged = false;
};

struct RunResult {
  std::string source;
  SourceEnd source_end;
  SourceStats source_stats;
  bool lock_step = false;
  std::uint64_t frames_in = 0;          // delivered by the source
  std::uint64_t dropped_no_slot = 0;    // live: pipeline behind, frame dropped at ingest
  std::uint64_t frames_planned = 0;     // reached the controller's mailbox
  std::uint64_t resized_buffers = 0;
  std::uint64_t rejected_frames = 0;    // smaller than the region grid (or empty): skipped at ingest, not in frames_in    // frames larger than the reserved size (one allocation each)
  LinkCounters to_binarize, to_label, to_correlate, to_plan, mailbox;
  TelemetryAggregates telemetry;
  ControlStats control;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // process CPU time (all threads) during the run
};

// Throws std::runtime_error (message names the file) when an output cannot
// be opened; nothing has started then.
[[nodiscard]] RunResult run_pipeline(const PipelineConfig& config, FrameSource& source);

}  // namespace tgboa::pipeline
