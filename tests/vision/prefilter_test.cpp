// vision.prefilter (box3) against OpenCV: cv::blur with a 3x3 kernel and
// replicated edges must give the same byte for every pixel, at widths around
// every vector length and the kernel's 1024-pixel blocks, with strides wider
// than the row, on every SIMD target compiled in; and the exact sums of
// cv::boxFilter (unnormalised) rounded to nearest say the same. Then what the
// filter is for: on a low-contrast noisy frame the chain with it decides the
// layout that is there, and FrameAnalyzer decides what the same chain
// decides on the frame OpenCV filtered.

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/synthetic_frames.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/prefilter.hpp"
#include "tgboa/vision/region_grid.hpp"
#include "tgboa/vision/simd_targets.hpp"

namespace tgboa::vision {
namespace {

cv::Mat random_gray(int width, int height, std::uint32_t seed) {
  cv::Mat m(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

cv::Mat to_mat(const core::ImageBuffer& b) {
  return cv::Mat(b.height_px(), b.width_px(), CV_8UC1, const_cast<std::uint8_t*>(b.data())).clone();
}

cv::Mat opencv_blur(const cv::Mat& src) {
  cv::Mat dst;
  cv::blur(src, dst, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  return dst;
}

// Independent of OpenCV's own rounding: the integer sums, then round to nearest.
cv::Mat rounded_sums(const cv::Mat& src) {
  cv::Mat sums;
  cv::boxFilter(src, sums, CV_32S, cv::Size(3, 3), cv::Point(-1, -1), false, cv::BORDER_REPLICATE);
  cv::Mat out(src.size(), CV_8UC1);
  for (int y = 0; y < src.rows; ++y) {
    for (int x = 0; x < src.cols; ++x) out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((sums.at<int>(y, x) + 4) / 9);
  }
  return out;
}

int differing(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) return -1;
  cv::Mat d;
  cv::compare(a, b, d, cv::CMP_NE);
  return cv::countNonZero(d);
}

// Sizes around the vector lengths (16/32/64 bytes, 8-32 u16 lanes), the
// 1024-pixel block, one row and one column.
std::vector<cv::Size> check_sizes() {
  std::vector<cv::Size> sizes;
  for (int w : {1, 2, 3, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 64, 65, 100, 640, 1023, 1024, 1025, 1026, 2049}) {
    for (int h : {1, 2, 3, 5}) sizes.emplace_back(w, h);
  }
  sizes.emplace_back(640, 480);
  sizes.emplace_back(333, 97);
  return sizes;
}

TEST(Prefilter, Box3EqualsOpenCvBlurAndTheRoundedSumsOnEveryTarget) {
  const std::vector<SimdTarget> targets = supported_simd_targets();
  ASSERT_FALSE(targets.empty());
  const std::vector<cv::Size> sizes = check_sizes();
  core::ImageBuffer out;
  for (const SimdTarget& t : targets) {
    pin_simd_target(t.bit);
    ASSERT_EQ(active_simd_target().bit, t.bit) << t.name;
    std::uint32_t seed = 1;
    for (const cv::Size& s : sizes) {
      const cv::Mat src = random_gray(s.width, s.height, seed++);
      box3_filter(gray_view_of(src), out);
      const cv::Mat got = to_mat(out);
      const std::string what = std::string(t.name) + " " + std::to_string(s.width) + "x" + std::to_string(s.height);
      EXPECT_EQ(differing(got, opencv_blur(src)), 0) << what;
      EXPECT_EQ(differing(got, rounded_sums(src)), 0) << what;
    }
    // The extremes: every sum at 0 and at 9 x 255, and the largest steps.
    for (const int level : {0, 255}) {
      const cv::Mat flat(37, 70, CV_8UC1, cv::Scalar(level));
      box3_filter(gray_view_of(flat), out);
      EXPECT_EQ(differing(to_mat(out), flat), 0) << t.name << " level " << level;
    }
    cv::Mat checker(40, 70, CV_8UC1);
    for (int y = 0; y < checker.rows; ++y) {
      for (int x = 0; x < checker.cols; ++x) checker.at<std::uint8_t>(y, x) = ((x + y) % 2 != 0) ? 255 : 0;
    }
    box3_filter(gray_view_of(checker), out);
    EXPECT_EQ(differing(to_mat(out), opencv_blur(checker)), 0) << t.name << " checkerboard";
  }
  pin_simd_target(0);
}

TEST(Prefilter, Box3ReadsTheViewsStrideNotItsWidth) {
  // A region of interest of a wider image: each row starts `stride` bytes
  // after the last, and the columns beside it must not leak in.
  const cv::Mat wide = random_gray(700, 60, 77);
  for (const int width : {1, 33, 500, 640}) {
    const cv::Mat roi = wide(cv::Rect(13, 5, width, 50));
    ASSERT_GT(roi.step[0], static_cast<std::size_t>(width));
    core::ImageBuffer out;
    box3_filter(gray_view_of(roi), out);
    EXPECT_EQ(differing(to_mat(out), opencv_blur(roi.clone())), 0) << width;
  }
}

TEST(Prefilter, NoneIsTheFrameItselfAndBox3AllocatesNothingOnceReserved) {
  const cv::Mat src = random_gray(640, 480, 5);
  core::ImageBuffer scratch;
  scratch.reserve(640, 480);
  const core::GrayView none = prefiltered(Prefilter::kNone, gray_view_of(src), scratch);
  EXPECT_EQ(none.data, src.data);
  EXPECT_EQ(none.stride_bytes, static_cast<std::ptrdiff_t>(src.step[0]));
  const bench::AllocCounter allocs;
  core::GrayView box{};
  for (int i = 0; i < 10; ++i) box = prefiltered(Prefilter::kBox3, gray_view_of(src), scratch);
  EXPECT_EQ(allocs.count(), 0u);
  EXPECT_EQ(box.data, scratch.data());
  EXPECT_EQ(box.width_px, 640);
  EXPECT_EQ(box.height_px, 480);
  EXPECT_EQ(box.stride_bytes, 640);
  EXPECT_EQ(differing(to_mat(scratch), opencv_blur(src)), 0);
  // An empty view gives an empty image, not a read.
  box3_filter(core::GrayView{}, scratch);
  EXPECT_EQ(scratch.width_px(), 0);
}

std::vector<int> free_ids(const Occupancy& o, const RegionGrid& grid) {
  std::vector<int> ids;
  for (int i = 0; i < o.region_count; ++i) {
    if (o.is_free(i)) ids.push_back(grid.region(i).id);
  }
  return ids;
}

std::vector<int> complement(const std::vector<int>& blocked) {
  std::vector<int> out;
  for (int id = 1; id <= 13; ++id) {
    if (std::find(blocked.begin(), blocked.end(), id) == blocked.end()) out.push_back(id);
  }
  return out;
}

// The low-contrast case of docs/robustness.md on still frames: obstacles at
// 140 +- 30 on a background of 90 +- 30 (uniform noise). Pixel by pixel the
// two overlap; after the 3x3 mean (sigma / 3) they do not, and an empty
// view's noise is no longer split into two classes that look like contrast.
TEST(Prefilter, Box3DecidesLowContrastNoisyLayoutsThatThePixelThresholdGetsWrong) {
  const RegionGrid grid(640, 480, 4, 4);
  const testing::FrameStyle style = testing::low_contrast_style();
  const std::vector<std::vector<int>> layouts = {{}, {1}, {7}, {2, 9, 10}, {4, 8, 12, 13}, {}, {3, 11}};
  VisionParams vision;
  vision.min_contrast_levels = 30;
  vision.min_object_area_px = 64;
  VisionParams filtered = vision;
  filtered.prefilter = Prefilter::kBox3;
  const plan::CameraParams camera;
  const plan::PlanParams plan;
  plan::FrameAnalyzer plain_chain(vision, camera, plan);
  plan::FrameAnalyzer box_chain(filtered, camera, plan);
  plan::FrameAnalyzer on_blurred(vision, camera, plan);
  int plain_wrong = 0;
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    const cv::Mat frame = testing::frame_with_objects_in(grid, layouts[i], 900u + static_cast<unsigned>(i), style);
    const plan::FrameAnalysis& a = box_chain.analyze(gray_view_of(frame));
    EXPECT_EQ(free_ids(a.occupancy, box_chain.grid()), complement(layouts[i])) << "layout " << i;
    const std::vector<int> box_free = free_ids(a.occupancy, box_chain.grid());
    const int box_threshold = a.threshold;
    // The analyzer's filter is OpenCV's blur followed by the unfiltered chain.
    const cv::Mat blurred = opencv_blur(frame);
    const plan::FrameAnalysis& b = on_blurred.analyze(gray_view_of(blurred));
    EXPECT_EQ(b.threshold, box_threshold) << "layout " << i;
    EXPECT_EQ(free_ids(b.occupancy, on_blurred.grid()), box_free) << "layout " << i;
    const plan::FrameAnalysis& p = plain_chain.analyze(gray_view_of(frame));
    plain_wrong += free_ids(p.occupancy, plain_chain.grid()) == complement(layouts[i]) ? 0 : 1;
  }
  // Without the filter the same settings get layouts wrong (empty views
  // split into noise, or obstacles under the contrast floor): the property
  // above is the filter's.
  EXPECT_GE(plain_wrong, 2);
}

}  // namespace
}  // namespace tgboa::vision
