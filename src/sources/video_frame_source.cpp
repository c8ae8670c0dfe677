#include "tgboa/sources/video_frame_source.hpp"

#include <algorithm>

#include "tgboa/ingest/ntp_time.hpp"

namespace tgboa::sources {

VideoFrameSource::VideoFrameSource(ingest::VideoSource source, bool live, int loops)
    : source_(std::move(source)), live_(live), loops_(std::max(1, loops)) {}

pipeline::SourceEnd VideoFrameSource::run(pipeline::FrameSink& sink) {
  if (stopped_.load(std::memory_order_relaxed)) return {true, false, "stopped"};
  // A file's loops play within one run (VideoSource seeks back to the start);
  // the stream time goes on increasing across them: a PTS that does not
  // increase starts the next loop, one frame after the last.
  source_.set_loops(loops_);
  std::int64_t pts_offset_ns = 0;
  std::int64_t last_out_ns = -1;
  std::int64_t prev_pts = -1;
  std::int64_t frame_step_ns = 0;
  bool sink_stopped = false;
  const ingest::Status st = source_.run([&](const ingest::DecodedFrame& d) {
    if (sink_stopped) return;
    pipeline::SourceFrame f;
    f.y = d.y;
    std::int64_t pts = d.pts_ns >= 0 ? d.pts_ns : (prev_pts >= 0 ? prev_pts + frame_step_ns : 0);
    if (prev_pts >= 0 && pts > prev_pts) frame_step_ns = pts - prev_pts;
    if (prev_pts >= 0 && pts <= prev_pts && loops_ > 1) pts_offset_ns = last_out_ns + frame_step_ns - pts;
    prev_pts = pts;
    f.pts_ns = pts + pts_offset_ns;
    last_out_ns = f.pts_ns;
    f.arrival_ns = d.arrival_ns;
    f.has_capture_time = d.has_capture_time;
    f.capture_unix_ns = d.has_capture_time ? ingest::ntp_to_unix_ns(d.capture_ntp_ns) : 0;
    frames_.fetch_add(1, std::memory_order_relaxed);
    if (!sink.on_frame(f)) {
      sink_stopped = true;
      source_.stop();
    }
  });
  if (!st.ok) return {false, false, st.message};
  if (!st.eos || sink_stopped) return {true, false, sink_stopped ? "stopped by the pipeline" : "stopped"};
  return {true, true, "end of stream"};
}

void VideoFrameSource::stop() noexcept {
  stopped_.store(true, std::memory_order_relaxed);
  source_.stop();
}

pipeline::SourceStats VideoFrameSource::stats() const noexcept {
  pipeline::SourceStats s;
  try {
    const ingest::SourceStats in = source_.stats();
    s.frames = frames_.load(std::memory_order_relaxed);
    s.decoder_errors = in.decoder_warnings + in.bus_errors;
    s.warnings = in.warnings;
    s.caps_changes = in.caps_changes;
    s.packets_lost = in.rtp_packets_lost;
    s.packets_late = in.rtp_packets_late;
    s.packets_duplicate = in.rtp_packets_duplicate;
    s.frames_dropped_at_sink = in.frames_dropped_at_sink;
    s.frames_discarded_damaged = in.frames_discarded_damaged;
    s.invalid_packets = in.rtp_invalid_packets + in.rtp_foreign_packets;
    s.srtp = in.srtp;
    s.srtp_packets = in.srtp_packets;
    s.srtp_auth_failures = in.srtp_auth_failures;
    s.srtp_replays = in.srtp_replays;
    s.srtp_streams_refused = in.srtp_streams_refused;
  } catch (...) {
    // stats() must not throw into a progress line; counters stay 0.
  }
  return s;
}

std::string VideoFrameSource::describe() const {
  std::string d = source_.description();
  if (loops_ > 1) d += " x" + std::to_string(loops_);
  return d;
}

}  // namespace tgboa::sources
