#pragma once
// Where frames come from: a GStreamer stream (live RTP, a recorded file, a
// test pattern; see ingest/) or an in-process renderer. The pipeline's ingest
// thread calls run(); the source calls the sink once per decoded frame, on
// that same thread, with pixels valid only during the call.

#include <cstdint>
#include <string>

#include "tgboa/core/gray_view.hpp"

namespace tgboa::pipeline {

struct SourceFrame {
  core::GrayView y;                 // luma plane, used directly as the gray frame
  std::int64_t pts_ns = 0;          // stream time
  std::int64_t arrival_ns = 0;      // CLOCK_MONOTONIC when the frame left the decoder/appsink
  bool has_capture_time = false;
  std::int64_t capture_unix_ns = 0; // sender's capture time, when stamped
  // The camera's roll and pitch at capture (vision.horizon: attitude), when
  // the source knows them (a renderer does; a video stream does not, and
  // the pipeline then asks the vehicle: Vehicle::roll_pitch_at).
  bool has_camera_attitude = false;
  double camera_roll_rad = 0.0;
  double camera_pitch_rad = 0.0;
};

// What run() ended with.
struct SourceEnd {
  bool ok = true;           // false: a stream error (message says which)
  bool end_of_stream = false;
  std::string message;
};

// Statistics a source can report; fields it cannot measure stay 0.
struct SourceStats {
  std::uint64_t frames = 0;
  std::uint64_t decoder_errors = 0;
  std::uint64_t warnings = 0;
  std::uint64_t caps_changes = 0;
  std::uint64_t packets_lost = 0;
  std::uint64_t packets_late = 0;
  std::uint64_t packets_duplicate = 0;
  std::uint64_t frames_dropped_at_sink = 0;  // decoded but never pulled (live appsink drop)
  std::uint64_t frames_discarded_damaged = 0;  // decoded after a packet loss, before an intact key frame
  std::uint64_t invalid_packets = 0;         // not RTP, or another payload type / SSRC
  // SRTP (ingest.srtp_key_file): packets into srtpdec and the three reasons it drops one.
  bool srtp = false;
  std::uint64_t srtp_packets = 0;
  std::uint64_t srtp_auth_failures = 0;
  std::uint64_t srtp_replays = 0;
  std::uint64_t srtp_streams_refused = 0;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Ingest thread. Return false to ask the source to stop.
  virtual bool on_frame(const SourceFrame& frame) noexcept = 0;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Ingest thread: produce frames until end of stream, error, or stop().
  virtual SourceEnd run(FrameSink& sink) = 0;
  // Any thread: ask run() to return soon (within ~50 ms).
  virtual void stop() noexcept = 0;
  // Live sources drop frames when the pipeline is behind; replay sources wait.
  [[nodiscard]] virtual bool live() const noexcept = 0;
  // Any thread.
  [[nodiscard]] virtual SourceStats stats() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  // Any thread (the telemetry writer's progress line): what the source adds
  // to it, e.g. the closed-loop demo's distance to goal. Empty by default.
  [[nodiscard]] virtual std::string progress_note() const { return {}; }
};

}  // namespace tgboa::pipeline
