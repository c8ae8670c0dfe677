#pragma once
// The stock path of `tgboa bench`: what a user writes with stock tools, on
// one thread — GStreamer decode -> videoconvert to BGR (ingest::
// BgrFileDecoder) -> cv::cvtColor -> the stock chain (stock_chain.hpp:
// threshold OTSU, connectedComponentsWithStats, countNonZero per region).
// Each step is timed per frame with steady_clock. Outside the timed steps,
// each frame's counts are checked against our own kernels
// (plan::FrameAnalyzer) on the very same gray image.
//
// Threading: run_stock_path() runs on the caller's thread (after_frame is
// called there too); GStreamer decodes on its own threads.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::bench {

struct StockFrame {
  std::uint64_t seq = 0;
  std::int64_t decode_ns = 0;     // blocked in the pull: decode + videoconvert to BGR, as the loop sees it
  std::int64_t cvt_ns = 0;        // cvtColor BGR2GRAY
  std::int64_t threshold_ns = 0;  // threshold OTSU
  std::int64_t cc_ns = 0;         // connectedComponentsWithStats
  std::int64_t count_ns = 0;      // countNonZero per region (objects below the minimum area erased first)
  int threshold = 0;
  FreeBits free{};
  bool matches_our_kernels = true;  // counts, free set and threshold equal FrameAnalyzer's on this gray
  // Our kernels (plan::FrameAnalyzer, its own steady_clock stamps) on the same
  // gray image on the same thread: the compute-only comparison. 0 unchecked.
  double ours_vision_us = 0.0;  // binarize + label + correlate
  double ours_chain_us = 0.0;   // ... + plan
};

struct StockRun {
  std::vector<StockFrame> frames;
  double wall_s = 0.0;  // the loop, minus the untimed check against our kernels
  double cpu_s = 0.0;   // process CPU (GStreamer's threads too), minus the check
  std::uint64_t kernel_mismatches = 0;
  std::string first_mismatch;  // what differed, for the report
};

// The settings the stock path and the check against our kernels use.
struct StockParams {
  vision::VisionParams vision;
  plan::CameraParams camera;
  plan::PlanParams plan;
};

struct StockOptions {
  bool check_against_our_kernels = true;
  std::uint64_t expected_frames = 0;  // reserved up front, so the loop itself does not grow vectors
  // Called after each frame (the allocation probe reads its counters here).
  std::function<void(std::uint64_t seq)> after_frame;
};

// Throws core::ConfigError for a bad file, std::runtime_error for a stream error.
[[nodiscard]] StockRun run_stock_path(const std::string& file, const StockParams& params, const StockOptions& options);

}  // namespace tgboa::bench
