#pragma once
// The real-time pipeline of docs/design.md's data flow, composed in one place:
//
//   source ─► ingest ─ring─► binarize ─ring─► label ─ring─► correlate ─ring─► plan ══mailbox══► vehicle
//      ▲                                                                        │ observers         │
//      └────────────── feedback (closed-loop sources) ◄──── vehicle state ◄─────┴───────────────────┘
//                                   every stage ─► telemetry queue ─► writer
//
// One thread per stage; links are SPSC rings of frame-slot indices from a
// preallocated pool, so frames are never copied between stages and the
// steady state allocates nothing. Live (a live source): a frame that finds
// no free slot is dropped and counted; inter-stage rings hold the whole pool
// and cannot overflow; the vehicle drains the mailbox and flies the newest
// plan. Lock-step (replay): every frame is processed (backpressure, nothing
// dropped) and the simulated vehicle's time follows frame PTS, so two runs
// of the same file give identical plans and flights.
//
// Frame identity: frame seq = the index (from 0) of the frame in the order
// the source delivered it; every delivered frame has exactly one fate:
// decided (frames_planned), dropped for want of a free slot (live), or
// rejected at ingest (too small for the region grid). See vehicle_feedback.hpp
// for how a closed-loop lock-step source waits on it.
//
// Failure path: the first exception thrown by a stage, the source or the
// vehicle is kept (RunResult::error names the stage), the run's abort flag is
// raised, the source is stopped and the feedback closed, every stage returns
// within one ring timeout (50 ms), the telemetry is drained and flushed, and
// run_pipeline() returns normally. No thread ends in std::terminate.
//
// run_pipeline() is called from the main thread and returns once the source
// ended (end of stream, error, or FrameSource::stop() from any thread) or the
// run failed, and every stage has stopped.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/state.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/pipeline/frame_observer.hpp"
#include "tgboa/pipeline/frame_source.hpp"
#include "tgboa/pipeline/pipeline_params.hpp"
#include "tgboa/pipeline/telemetry_writer.hpp"
#include "tgboa/pipeline/vehicle.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_params.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::pipeline {

// The settings of a run; the graph's parts (source, vehicle, observers) are
// passed beside it (PipelineParts).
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
  // Closed-loop flight to a goal: the plan thread aims at goal_world_m from
  // the position the vehicle reports (its feedback) instead of
  // plan.goal_direction, and shortens the vector when the goal is nearer
  // than plan.distance_m.
  bool has_goal = false;
  Eigen::Vector3d goal_world_m = Eigen::Vector3d::Zero();
};

// The parts of the graph that are not settings. The caller owns them; they
// must outlive run_pipeline().
struct PipelineParts {
  FrameSource& source;
  Vehicle* vehicle = nullptr;               // null: a SimulatedVehicle built from the config
  std::vector<FrameObserver*> observers{};  // called on the plan thread (frame_observer.hpp)
};

struct LinkCounters {
  std::uint64_t pushed = 0;
  std::uint64_t dropped = 0;
};

// The first failure of a run: which stage ("source", "ingest", "binarize",
// "label", "correlate", "plan", "vehicle") and its exception's message.
struct RunError {
  std::string stage;
  std::string what;
};

struct RunResult {
  std::string source;
  std::string vehicle;
  SourceEnd source_end;
  SourceStats source_stats;
  bool lock_step = false;
  std::uint64_t frames_in = 0;          // delivered by the source: planned + dropped_no_slot + rejected_frames
  std::uint64_t dropped_no_slot = 0;    // live: pipeline behind, frame dropped at ingest
  std::uint64_t frames_planned = 0;     // reached the controller's mailbox
  std::uint64_t resized_buffers = 0;    // frames larger than the reserved size (one allocation each)
  std::uint64_t rejected_frames = 0;    // smaller than the region grid (or empty): counted and skipped at ingest
  LinkCounters to_binarize, to_label, to_correlate, to_plan, mailbox;
  TelemetryAggregates telemetry;
  ControlStats control;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // process CPU time (all threads) during the run
  std::optional<RunError> error;  // set when the run failed
};

// Throws std::runtime_error (message names the file) when an output cannot
// be opened; nothing has started then. Every later failure is reported in
// RunResult::error, never thrown.
[[nodiscard]] RunResult run_pipeline(const PipelineConfig& config, const PipelineParts& parts);
// The simulated vehicle of the config, no observers.
[[nodiscard]] RunResult run_pipeline(const PipelineConfig& config, FrameSource& source);

}  // namespace tgboa::pipeline
