#pragma once
// Adapts ingest::VideoSource (GStreamer) to the pipeline's FrameSource: live
// RTP, or a recorded file replayed `loops` times with PTS continuing across
// loops so simulated time keeps going forward. Wiring only: ingest and
// pipeline know nothing of each other; this module joins them.
//
// Threading: run() on the ingest thread; stop() and stats() from any thread.

#include <atomic>
#include <string>

#include "tgboa/ingest/video_source.hpp"
#include "tgboa/pipeline/frame_source.hpp"

namespace tgboa::sources {

class VideoFrameSource final : public pipeline::FrameSource {
 public:
  VideoFrameSource(ingest::VideoSource source, bool live, int loops);

  pipeline::SourceEnd run(pipeline::FrameSink& sink) override;
  void stop() noexcept override;
  [[nodiscard]] bool live() const noexcept override { return live_; }
  [[nodiscard]] pipeline::SourceStats stats() const noexcept override;
  [[nodiscard]] std::string describe() const override;

 private:
  ingest::VideoSource source_;
  bool live_;
  int loops_;
  std::atomic<bool> stopped_{false};
  std::atomic<std::uint64_t> frames_{0};
};

}  // namespace tgboa::sources
