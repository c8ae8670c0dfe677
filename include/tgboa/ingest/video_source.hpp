#pragma once
// A decoded video stream as a sequence of Y planes: live RTP over UDP
// (H.264 or JPEG), a recorded file, or a test pattern. The only GStreamer
// user in the project; this header does not include GStreamer (pimpl).
//
// Threads:
//   - open_*(), the destructor and moves: the owner's thread, never while
//     run() is executing.
//   - run(): one thread at a time (the pipeline's ingest thread). It calls the
//     callback synchronously in that thread.
//   - stop(), stats(), description(): any thread, any time while the object
//     lives (atomics; stats() also reads the jitter buffer under its lock).
//
// Errors: bad arguments and anything detectable before streaming (port out of
// range, missing element, socket that cannot be bound, missing or unplayable
// file) throw core::ConfigError from open_*() with one line naming the key.
// Failures while streaming are returned by run() as an error Status.

#include <cstdint>
#include <memory>
#include <string>

#include "tgboa/ingest/decoded_frame.hpp"
#include "tgboa/ingest/frame_callback.hpp"
#include "tgboa/ingest/ingest_params.hpp"
#include "tgboa/ingest/source_stats.hpp"
#include "tgboa/ingest/status.hpp"

namespace tgboa::ingest {

class VideoSource {
 public:
  using Stats = SourceStats;

  // Live RTP on bind_address:port: udpsrc ! rtpjitterbuffer ! depay ! parse !
  // decoder ! appsink (drop oldest, max appsink_max_buffers, no clock sync).
  // Binds the socket here, so a port in use fails now. With srtp_key_file:
  // udpsrc ! srtpdec ! ..., the key file read here (a bad one throws, naming
  // ingest.srtp_key_file) and the RTP gate on srtpdec's output. Throws
  // core::ConfigError.
  [[nodiscard]] static VideoSource open_rtp(int port, const IngestParams& params);

  // Any file GStreamer can demux and decode (decodebin). Every frame is
  // delivered (the decoder blocks while the appsink is full); `realtime` paces
  // at the file's frame rate, otherwise as fast as possible. Prerolls here, so
  // a missing or non-video file throws core::ConfigError now.
  [[nodiscard]] static VideoSource open_file(const std::string& path, bool realtime, const IngestParams& params);

  // videotestsrc (moving ball) in I420, paced at fps like a camera, ending
  // (EOS) after `frames` frames. Throws core::ConfigError on bad sizes.
  [[nodiscard]] static VideoSource open_test_pattern(int width_px, int height_px, int fps, int frames);

  VideoSource(VideoSource&& other) noexcept;
  VideoSource& operator=(VideoSource&& other) noexcept;
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;
  ~VideoSource();

  // Streams until stop(), end of stream or an error, calling `on_frame` for
  // each decoded frame in this thread; the frame's pixels are valid only
  // during the call. Each run() starts the pipeline afresh (a file from its
  // start, seq from 0) and stops it (socket closed) before returning.
  // Exceptions thrown by the callback propagate after the pipeline is stopped.
  // A file with set_loops(n) plays n times within one run(): at its end it
  // is seeked back to the start (flushing), so the decoder and the pipeline
  // are built once, however long a soak runs; PTS start again at each loop.
  Status run(FrameCallback on_frame);

  // Files only (ignored otherwise): play n >= 1 times per run(). Not while running.
  void set_loops(int n) noexcept;

  // Asks run() to return; it does within about pull_timeout_ms plus the
  // current callback. Sticky until the next run() starts. Any thread.
  void stop() noexcept;

  [[nodiscard]] Stats stats() const;
  // "rtp h264 0.0.0.0:5000", "file x.mkv", ... for log lines. Any thread.
  [[nodiscard]] const std::string& description() const noexcept;

  struct Impl;

 private:
  explicit VideoSource(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tgboa::ingest
