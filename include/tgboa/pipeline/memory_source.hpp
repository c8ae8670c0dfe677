#pragma once
// An in-process frame source: frames from memory (prepared frames cycled, or
// a generator), delivered as a live camera would (paced at fps, live()
// true: the pipeline drops when behind) or as a replay (as fast as the
// pipeline takes them). Used by the tests, the allocation proof and the
// closed-loop demo's direct transport.
//
// Threading: run() on the ingest thread; stop() from any thread.

#include <atomic>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "tgboa/pipeline/frame_source.hpp"

namespace tgboa::pipeline {

class MemoryFrameSource final : public FrameSource {
 public:
  // frames are cycled until `count` frames were delivered; pts advances by 1/fps.
  MemoryFrameSource(std::vector<cv::Mat> frames, std::uint64_t count, double fps_hz, bool live);

  SourceEnd run(FrameSink& sink) override;
  void stop() noexcept override { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool live() const noexcept override { return live_; }
  [[nodiscard]] SourceStats stats() const noexcept override;
  [[nodiscard]] std::string describe() const override;

 private:
  std::vector<cv::Mat> frames_;
  std::uint64_t count_;
  double fps_hz_;
  bool live_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> delivered_{0};
};

}  // namespace tgboa::pipeline
