#pragma once
// The pieces of `tgboa bench` that drive the real system: the seeded
// recording, the pipeline runs (fast replay, paced replay, live RTP
// loopback) and the per-frame records they leave in their JSONL. Shared by
// the bench command and the allocation probe (tgboa_bench_allocs). Wiring
// only; main thread, except where a function says it starts a thread.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tgboa/app/profile.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::app::bench {

using FreeBits = std::array<std::uint64_t, vision::kMaxRegions / 64>;

// What the bench records and replays: a seeded moving-obstacle scene.
struct SceneSpec {
  int width_px = 640;
  int height_px = 480;
  int fps = 90;
  std::uint64_t frames = 5400;
  std::uint32_t seed = 1;
  int obstacles = 6;
  double max_speed_px_per_frame = 3.0;
};

// One frame as the pipeline's JSONL reports it (latencies in us).
struct PipelineFrame {
  std::uint64_t seq = 0;
  double ingest_us = 0, binarize_us = 0, label_us = 0, correlate_us = 0, plan_us = 0, total_us = 0;
  double capture_to_plan_us = -1.0;  // < 0: no RFC 6051 stamp
  FreeBits free{};
};

struct PipelineRun {
  std::string name;
  pipeline::RunResult result;
  std::vector<PipelineFrame> frames;  // in seq order
};

// Encodes the scene into an H.264 Matroska file (ingest::VideoFileWriter).
// Returns the encoding wall time in seconds; throws std::runtime_error.
double make_recording(const std::string& path, const SceneSpec& scene);

// A pipeline config from the profile, writing per-frame JSONL to `jsonl`
// (empty: none), no progress lines.
[[nodiscard]] pipeline::PipelineConfig bench_config(const Profile& profile, bool lock_step, const std::string& jsonl);

// The recording through run_pipeline: fast = lock-step, every frame, as fast
// as the pipeline goes; paced = the file's 90 fps (appsink sync) into the
// live pipeline (lock_step=false), so a frame the pipeline cannot take is
// dropped and counted.
[[nodiscard]] PipelineRun run_replay(const std::string& name, const std::string& file, bool paced,
                                     const Profile& profile, const std::string& jsonl);

// Live RTP loopback: a thread renders the scene and sends it with
// ingest::RtpSender at the scene's fps to 127.0.0.1:port; this thread
// receives it with VideoSource::open_rtp into the live pipeline.
[[nodiscard]] PipelineRun run_rtp_loopback(const std::string& name, const SceneSpec& scene, int port,
                                           const Profile& profile, const std::string& jsonl);

// Reads a pipeline JSONL (throws std::runtime_error on a malformed line).
[[nodiscard]] std::vector<PipelineFrame> read_frames_jsonl(const std::string& path);

// A free UDP port on 127.0.0.1 (bound and released; a tiny race remains).
[[nodiscard]] int free_udp_port();

// Process CPU time (all threads), seconds.
[[nodiscard]] double process_cpu_s();

}  // namespace tgboa::app::bench
