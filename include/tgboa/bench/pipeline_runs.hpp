#pragma once
// The runs of our real-time pipeline that `tgboa bench` measures, each the
// full threaded pipeline::run_pipeline() on the bench recording or stream:
// fast replay (lock-step), paced replay (the file's fps into the live
// pipeline) and a live RTP loopback. Each run's frames come from a
// FrameCollector observing the plan thread, not from its JSONL (which is
// written only when a path is given).
//
// Threading: every function runs on the caller's thread (the pipeline's own
// threads are started and joined by run_pipeline()); run_rtp_loopback()
// also starts and joins the sender thread.

#include <cstdint>
#include <string>
#include <vector>

#include "tgboa/bench/pipeline_frame.hpp"
#include "tgboa/bench/recording.hpp"
#include "tgboa/ingest/ingest_params.hpp"
#include "tgboa/pipeline/pipeline.hpp"

namespace tgboa::bench {

struct PipelineRun {
  std::string name;
  pipeline::RunResult result;
  std::vector<PipelineFrame> frames;  // in seq order
};

// What every run needs beside its input; the video reaches the pipeline
// through sources::VideoFrameSource.
struct RunSetup {
  pipeline::PipelineConfig config;  // the profile's settings; lock_step and telemetry are set per run
  ingest::IngestParams ingest;
};

// The config of one run: lock_step as given, per-frame JSONL to `jsonl`
// (empty: none), no progress lines.
[[nodiscard]] pipeline::PipelineConfig bench_config(const pipeline::PipelineConfig& base, bool lock_step,
                                                    const std::string& jsonl);

// The recording through run_pipeline: fast = lock-step, every frame, as fast
// as the pipeline goes; paced = the file's fps (appsink sync) into the live
// pipeline (lock_step=false), so a frame the pipeline cannot take is dropped
// and counted. expected_frames reserves the collector.
[[nodiscard]] PipelineRun run_replay(const std::string& name, const std::string& file, bool paced,
                                     const RunSetup& setup, const std::string& jsonl, std::uint64_t expected_frames);

// Live RTP loopback: a thread renders the scene and sends it with
// ingest::RtpSender at the scene's fps (core::Pacer) to 127.0.0.1:port; this
// thread receives it with VideoSource::open_rtp into the live pipeline.
// vehicle: null for the simulated one of the config, else the caller's
// (the MAVLink run: a pipeline::Vehicle talking to a MavlinkResponder).
[[nodiscard]] PipelineRun run_rtp_loopback(const std::string& name, const SceneSpec& scene, int port,
                                           const RunSetup& setup, const std::string& jsonl,
                                           pipeline::Vehicle* vehicle = nullptr);

}  // namespace tgboa::bench
