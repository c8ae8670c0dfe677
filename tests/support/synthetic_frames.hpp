#pragma once
// Seeded synthetic frames for tests and benchmarks: a dark, noisy background
// with bright objects placed exactly where a test needs them. Deterministic
// for a given seed (std::mt19937 with explicit distributions arithmetic).

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "tgboa/vision/region_grid.hpp"

namespace tgboa::testing {

struct FrameStyle {
  int background_level = 45;
  int background_noise = 12;  // uniform +-
  int object_level = 205;
  int object_noise = 12;
  int inset_px = 10;          // gap between an object and its region's border
};

// The low-contrast case of docs/robustness.md: objects at 140 +- 30 on a
// background of 90 +- 30, so the two overlap pixel by pixel.
[[nodiscard]] inline FrameStyle low_contrast_style() {
  FrameStyle s;
  s.background_level = 90;
  s.background_noise = 30;
  s.object_level = 140;
  s.object_noise = 30;
  return s;
}

// A frame whose objects are filled rectangles inset in the given regions
// (1-based ids of grid); every other region is empty background.
[[nodiscard]] cv::Mat frame_with_objects_in(const vision::RegionGrid& grid, const std::vector<int>& region_ids,
                                            std::uint32_t seed, const FrameStyle& style = {});

// A frame with `objects` random ellipses and rectangles of random size.
[[nodiscard]] cv::Mat random_object_frame(int width_px, int height_px, int objects, std::uint32_t seed,
                                          const FrameStyle& style = {});

// Uniform noise image (every grey level, worst case for the labeller).
[[nodiscard]] cv::Mat random_noise_frame(int width_px, int height_px, std::uint32_t seed);

// `count` small images (1-200 x 1-120 px) with random histogram shapes:
// pixels uniform in a random [lo, hi], mixed in a random share with uniform
// noise, so narrow, flat and multi-modal histograms all occur. The same
// seed gives the same images.
[[nodiscard]] std::vector<cv::Mat> random_histogram_frames(int count, std::uint32_t seed);

// The paper's three experiments: regions holding objects (Sections 3.1-3.3).
[[nodiscard]] std::vector<int> paper_experiment_blocked(int experiment);

}  // namespace tgboa::testing
