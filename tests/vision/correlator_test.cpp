#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/synthetic_frames.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"

namespace tgboa::vision {
namespace {

core::GrayView view_of(const cv::Mat& m) { return {m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)}; }

Occupancy correlate(const cv::Mat& mask, const VisionParams& p, const RegionGrid& g) {
  ComponentLabeller labeller(mask.cols, mask.rows);
  RegionCorrelator correlator(p);
  correlator.reserve(mask.cols, mask.rows);
  Occupancy occ;
  correlator.process(labeller.process(view_of(mask)), g, occ);
  return occ;
}

// Reference: per-pixel count of the (filtered, dilated) mask in each region.
std::vector<long long> reference_overlap(const cv::Mat& mask, const VisionParams& p, const RegionGrid& g) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat kept = cv::Mat::zeros(mask.size(), CV_8UC1);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && l < n && stats.at<int>(l, cv::CC_STAT_AREA) >= p.min_object_area_px) kept.at<std::uint8_t>(y, x) = 255;
    }
  }
  if (p.safety_margin_px > 0) {
    const int k = 2 * p.safety_margin_px + 1;
    cv::dilate(kept, kept, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)), cv::Point(-1, -1), 1,
               cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  std::vector<long long> out(static_cast<std::size_t>(g.region_count()), 0);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (kept.at<std::uint8_t>(y, x)) ++out[static_cast<std::size_t>(g.cell_region(g.row_of_y(y), g.col_of_x(x)))];
    }
  }
  return out;
}

TEST(RegionCorrelator, EqualsPixelCountsWithAreaFilterAndMargin) {
  const RegionGrid g(640, 480, 4, 4);
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    cv::Mat f = testing::random_object_frame(640, 480, 3 + static_cast<int>(seed % 6), seed);
    cv::Mat mask;
    cv::threshold(f, mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    VisionParams p;
    p.min_object_area_px = static_cast<int>(seed % 3) * 900;
    p.safety_margin_px = static_cast<int>(seed % 4) * 5;
    const auto expected = reference_overlap(mask, p, g);
    const Occupancy occ = correlate(mask, p, g);
    for (int i = 0; i < g.region_count(); ++i) {
      ASSERT_EQ(occ.overlap_px[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)])
          << "seed " << seed << " R" << i + 1 << " margin " << p.safety_margin_px;
      EXPECT_EQ(occ.is_free(i), expected[static_cast<std::size_t>(i)] == 0);
    }
  }
}

TEST(RegionCorrelator, OnePixelOverTheBorderBlocksTheNeighbour) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  // A bar inside R7 (cells x 0..159, y 120..239) reaching x = 160: one pixel
  // column inside R1.
  cv::rectangle(mask, cv::Rect(20, 150, 141, 40), cv::Scalar(255), cv::FILLED);
  const Occupancy occ = correlate(mask, VisionParams{}, g);
  EXPECT_EQ(occ.overlap_px[6], 140 * 40);
  EXPECT_EQ(occ.overlap_px[0], 40);
  EXPECT_FALSE(occ.is_free(0));
  EXPECT_EQ(occ.free_count, 11);
  // The same bar one pixel shorter leaves R1 free.
  mask.setTo(0);
  cv::rectangle(mask, cv::Rect(20, 150, 140, 40), cv::Scalar(255), cv::FILLED);
  EXPECT_TRUE(correlate(mask, VisionParams{}, g).is_free(0));
}

TEST(RegionCorrelator, EmptyAndFullFrames) {
  const RegionGrid g(320, 240, 4, 4);
  const Occupancy empty = correlate(cv::Mat::zeros(240, 320, CV_8UC1), VisionParams{}, g);
  EXPECT_EQ(empty.free_count, 13);
  EXPECT_EQ(empty.kept_objects, 0);
  const Occupancy full = correlate(cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)), VisionParams{}, g);
  EXPECT_EQ(full.free_count, 0);
  EXPECT_EQ(full.overlap_px[0], 160 * 120);
}

TEST(RegionCorrelator, TinyObjectsBelowTheMinimumAreaAreIgnored) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(mask, cv::Rect(300, 200, 3, 3), cv::Scalar(255), cv::FILLED);  // 9 px in R1
  VisionParams p;
  EXPECT_FALSE(correlate(mask, p, g).is_free(0));  // paper default: any pixel blocks
  p.min_object_area_px = 10;
  const Occupancy occ = correlate(mask, p, g);
  EXPECT_TRUE(occ.is_free(0));
  EXPECT_EQ(occ.kept_objects, 0);
}

TEST(RegionCorrelator, ToleranceAllowsAFewPixels) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(mask, cv::Rect(300, 200, 5, 5), cv::Scalar(255), cv::FILLED);  // 25 px in R1
  VisionParams p;
  p.overlap_tolerance_px = 25;
  EXPECT_TRUE(correlate(mask, p, g).is_free(0));
  p.overlap_tolerance_px = 24;
  EXPECT_FALSE(correlate(mask, p, g).is_free(0));
}

}  // namespace
}  // namespace tgboa::vision
