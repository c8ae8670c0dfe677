#include "tgboa/pipeline/memory_source.hpp"

#include <cmath>
#include <stdexcept>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/pacer.hpp"

namespace tgboa::pipeline {

MemoryFrameSource::MemoryFrameSource(std::vector<cv::Mat> frames, std::uint64_t count, double fps_hz, bool live)
    : frames_(std::move(frames)), count_(count), fps_hz_(fps_hz), live_(live) {
  if (frames_.empty()) throw std::invalid_argument("memory source needs at least one frame");
  for (const cv::Mat& f : frames_) {
    if (f.type() != CV_8UC1) throw std::invalid_argument("memory source frames must be 8-bit gray");
  }
  if (!(fps_hz_ > 0.0)) throw std::invalid_argument("memory source fps must be positive");
}

SourceEnd MemoryFrameSource::run(FrameSink& sink) {
  core::Pacer pacer(fps_hz_);
  const std::int64_t period_ns = pacer.period_ns();
  for (std::uint64_t i = 0; i < count_; ++i) {
    if (stop_.load(std::memory_order_relaxed)) return {true, false, "stopped"};
    // Live: paced like a camera, on absolute deadlines.
    if (live_) (void)pacer.wait_next();
    const cv::Mat& m = frames_[static_cast<std::size_t>(i % frames_.size())];
    SourceFrame f;
    f.y = core::GrayView{m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)};
    f.pts_ns = static_cast<std::int64_t>(i) * period_ns;
    f.arrival_ns = core::monotonic_ns();
    delivered_.fetch_add(1, std::memory_order_relaxed);
    if (!sink.on_frame(f)) return {true, false, "stopped by the pipeline"};
  }
  return {true, true, "end of stream"};
}

SourceStats MemoryFrameSource::stats() const noexcept {
  SourceStats s;
  s.frames = delivered_.load(std::memory_order_relaxed);
  return s;
}

std::string MemoryFrameSource::describe() const {
  return "memory (" + std::to_string(frames_.size()) + " frames " + std::to_string(frames_[0].cols) + "x" +
         std::to_string(frames_[0].rows) + ", " + (live_ ? "live" : "replay") + ")";
}

}  // namespace tgboa::pipeline
