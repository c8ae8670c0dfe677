#pragma once
// The stock OpenCV chain, written once: what a user would write with stock
// tools, and the reference our own kernels are checked against (`tgboa bench`,
// bench/vision_bench.cpp, the vision tests):
//
//   gray -> cv::threshold(THRESH_OTSU; BINARY for bright objects, BINARY_INV
//   for dark) -> cv::connectedComponentsWithStats(8-connected, CV_32S) ->
//   objects below vision.min_object_area_px erased -> cv::countNonZero per
//   region rect of vision::RegionGrid; a region is free when its count is at
//   most vision.overlap_tolerance_px.
//
// Each step is a method of its own, so a check or a benchmark can take one
// step alone; run() is the whole chain with each step timed (steady_clock).
// The matrices are members: frames of one size reuse them.
//
// Threading: an instance belongs to one thread; instances share nothing.

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "tgboa/vision/region_grid.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::bench {

// Free regions as a bit set (bit i: region R(i+1)), as pipeline::FrameRecord keeps them.
using FreeBits = std::array<std::uint64_t, vision::kMaxRegions / 64>;

// Nanoseconds of run()'s timed steps.
struct StockStepTimes {
  std::int64_t threshold_ns = 0;  // threshold OTSU
  std::int64_t cc_ns = 0;         // connectedComponentsWithStats
  std::int64_t count_ns = 0;      // small objects erased, countNonZero per region
};

class StockChain {
 public:
  explicit StockChain(const vision::VisionParams& params = {});

  // cv::threshold of gray (CV_8UC1) with THRESH_OTSU into mask(); returns the threshold.
  int threshold(const cv::Mat& gray);
  // connectedComponentsWithStats of mask into labels(), stats() and
  // centroids(); returns the number of objects (the background not counted).
  int label(const cv::Mat& mask);
  // Clears the pixels of mask whose object (labels() of the last label() on
  // this mask) is smaller than min_object_area_px; nothing when that is 0.
  void erase_small_objects(cv::Mat& mask);
  // countNonZero of mask per region rect of grid into counts() and free_bits().
  void count(const cv::Mat& mask, const vision::RegionGrid& grid);

  // The whole chain on gray: threshold, label, erase, count (the mask is
  // mask(), erased in place). Returns the threshold; times, when given, get
  // each step's duration.
  int run(const cv::Mat& gray, const vision::RegionGrid& grid, StockStepTimes* times = nullptr);

  [[nodiscard]] const vision::VisionParams& params() const noexcept { return params_; }
  [[nodiscard]] const cv::Mat& mask() const noexcept { return mask_; }
  [[nodiscard]] const cv::Mat& labels() const noexcept { return labels_; }
  [[nodiscard]] const cv::Mat& stats() const noexcept { return stats_; }
  [[nodiscard]] const cv::Mat& centroids() const noexcept { return centroids_; }
  [[nodiscard]] int objects() const noexcept { return objects_; }
  [[nodiscard]] const std::vector<int>& counts() const noexcept { return counts_; }
  [[nodiscard]] const FreeBits& free_bits() const noexcept { return free_; }
  [[nodiscard]] bool is_free(int region_index) const noexcept {
    return (free_[static_cast<std::size_t>(region_index / 64)] >> (region_index % 64)) & 1u;
  }

 private:
  vision::VisionParams params_;
  cv::Mat mask_, labels_, stats_, centroids_, keep_lut_;
  int objects_ = 0;
  std::vector<int> counts_;
  FreeBits free_{};
};

}  // namespace tgboa::bench
